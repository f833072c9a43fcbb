# pose: camera model (pinhole + OpenCV distortion), camera-to-probe extrinsic,
# the paper's homography pose (eq. 12-14) and the ellipse (conic) pose with
# orientation, both with a first-order position covariance. Flight path.
file(GLOB pose_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aarvis_pose STATIC ${pose_sources})
add_library(aarvis::pose ALIAS aarvis_pose)
target_include_directories(aarvis_pose PUBLIC include)
target_link_libraries(aarvis_pose PUBLIC Eigen3::Eigen)
aarvis_flight_rules(aarvis_pose)

if(AARVIS_BUILD_TESTS)
  file(GLOB pose_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp)
  aarvis_add_test(pose_tests SOURCES ${pose_tests} LIBS aarvis::pose)
  # Monte-Carlo covariance checks and the inclination sweep's assertions:
  # thousands of solves, so host-release only.
  aarvis_add_test(pose_scenario_tests SOURCES test/pose_mc_scenario.cpp LIBS aarvis::pose
                  LABELS scenario)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_pose.cpp)
  add_executable(bench_pose bench/bench_pose.cpp)
  target_link_libraries(bench_pose PRIVATE aarvis::pose)
  aarvis_host_rules(bench_pose)
endif()
