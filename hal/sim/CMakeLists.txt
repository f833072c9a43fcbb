# hal/sim: the host-sim board's HAL parts (host-only code): the camera that
# plays an aarvis-sim scenario directory, the candump-log CAN bus and the
# lock-step clock, and the counting Health (header-only:
# counting_health.hpp). In real time the board uses hal/linux's PosixClock.
find_package(Threads REQUIRED)
add_library(aarvis_sim_board STATIC
  src/lockstep_clock.cpp
  src/scenario_camera.cpp
  src/candump_can.cpp)
add_library(aarvis::sim_board ALIAS aarvis_sim_board)
target_include_directories(aarvis_sim_board PUBLIC include)
target_link_libraries(aarvis_sim_board PUBLIC aarvis::hal aarvis::io aarvis::hal_linux
                                               Threads::Threads)
aarvis_host_rules(aarvis_sim_board)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(sim_board_tests
    SOURCES test/lockstep_clock_test.cpp test/scenario_camera_test.cpp test/candump_can_test.cpp
            test/counting_health_test.cpp
    LIBS aarvis::sim_board)
  target_compile_definitions(sim_board_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
