add_library(aarvis_imaging STATIC src/image_ops.cpp)
add_library(aarvis::imaging ALIAS aarvis_imaging)
target_include_directories(aarvis_imaging PUBLIC include)
target_link_libraries(aarvis_imaging PUBLIC Eigen3::Eigen)
aarvis_flight_rules(aarvis_imaging)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(imaging_tests SOURCES test/image_test.cpp LIBS aarvis::imaging)
endif()
