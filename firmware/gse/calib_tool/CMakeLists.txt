# aarvis-calib: validates a calibration file with the firmware's own reader
# (aarvis::calibration), prints parameters and reprojection sanity checks,
# converts ROS camera_info to OpenCV YAML. Host only (gse/).
add_library(aarvis_calib_tool_core STATIC src/calib_check.cpp src/cli.cpp)
target_include_directories(aarvis_calib_tool_core PUBLIC src)
target_link_libraries(aarvis_calib_tool_core PUBLIC aarvis::calibration aarvis::pose)
aarvis_host_rules(aarvis_calib_tool_core)

add_executable(aarvis-calib src/main.cpp)
target_link_libraries(aarvis-calib PRIVATE aarvis_calib_tool_core)
aarvis_host_rules(aarvis-calib)

# The ground tools' package (aarvis-ground, docs/building.md).
install(TARGETS aarvis-calib RUNTIME DESTINATION bin COMPONENT ground)
aarvis_man_page(aarvis-calib COMPONENTS ground
  SUMMARY "check and convert aarvis camera calibrations"
  DESCRIPTION "aarvis-calib validates a camera calibration file (OpenCV or ROS YAML), prints\nit with its sanity checks, and converts between the formats."
  DOCS "docs/calibration.md")

if(AARVIS_BUILD_TESTS)
  # aarvis::sim_scene: the simulator's calib.yaml must pass the checks.
  aarvis_add_test(calib_tool_tests SOURCES test/calib_tool_test.cpp
                  LIBS aarvis_calib_tool_core aarvis::sim_scene)
  target_compile_definitions(calib_tool_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
