# imaging: views, fixed storage, pyramids, sampling, gradients, Sobel edges.
# Shared by the tracker and the detector; sources and tests are globbed so
# both can add files here without editing this list.
file(GLOB imaging_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aarvis_imaging STATIC ${imaging_sources})
# (the float kernels equal their references bit for bit on both machines
# because nothing is built with fused multiply-add: the top CMakeLists.txt)
add_library(aarvis::imaging ALIAS aarvis_imaging)
target_include_directories(aarvis_imaging PUBLIC include)
target_link_libraries(aarvis_imaging PUBLIC Eigen3::Eigen)
aarvis_flight_rules(aarvis_imaging)

if(AARVIS_BUILD_TESTS)
  file(GLOB imaging_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp)
  aarvis_add_test(imaging_tests SOURCES ${imaging_tests} LIBS aarvis::imaging)
endif()
