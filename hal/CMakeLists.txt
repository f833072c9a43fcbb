# hal: pure interfaces (camera, CAN bus, clock, health) the boards implement.
# The interface headers include no OS header and allocate nothing.
add_library(aarvis_hal INTERFACE)
add_library(aarvis::hal ALIAS aarvis_hal)
target_include_directories(aarvis_hal INTERFACE include)

# Board implementations: simulator (host only) and Linux drivers.
foreach(part sim linux)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
