# algo: pure vision and geometry on the flight path. No OS calls, no heap,
# no exceptions; depends on nothing but Eigen. One folder per component, each
# with its public headers, sources, tests and a short design note (README.md).
set(AARVIS_ALGO_COMPONENTS imaging tracker detector pose)

add_library(aarvis_algo INTERFACE)
add_library(aarvis::algo ALIAS aarvis_algo)
foreach(component IN LISTS AARVIS_ALGO_COMPONENTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
    target_link_libraries(aarvis_algo INTERFACE aarvis::${component})
  endif()
endforeach()
