# calibration: camera calibration YAML (OpenCV FileStorage and ROS
# camera_info) -> pose::CameraIntrinsics, and the OpenCV-format writer.
# Init-time code (libyaml allocates), so host rules; it uses no exceptions
# and no standard containers and keeps the flight-path grep clean.
find_path(AARVIS_YAML_INCLUDE_DIR yaml.h REQUIRED)
if(AARVIS_STATIC_EXECUTABLES)
  find_library(AARVIS_YAML_LIBRARY NAMES libyaml.a yaml REQUIRED)
else()
  find_library(AARVIS_YAML_LIBRARY NAMES yaml REQUIRED)
endif()

add_library(aarvis_calibration STATIC src/calibration.cpp src/sanity.cpp)
add_library(aarvis::calibration ALIAS aarvis_calibration)
target_include_directories(aarvis_calibration PUBLIC include)
target_include_directories(aarvis_calibration SYSTEM PRIVATE ${AARVIS_YAML_INCLUDE_DIR})
target_link_libraries(aarvis_calibration PUBLIC aarvis::pose aarvis::io PRIVATE ${AARVIS_YAML_LIBRARY})
aarvis_host_rules(aarvis_calibration)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(calibration_tests SOURCES test/calibration_test.cpp test/sanity_test.cpp
                  test/bounds_test.cpp LIBS aarvis::calibration)
  target_compile_definitions(calibration_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
