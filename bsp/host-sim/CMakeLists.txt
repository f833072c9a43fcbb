# host-sim: the simulator board (hal/sim's camera, CAN log and lock-step
# clock; hal/linux's PosixClock in real time; tests/sim's scenario truth and
# fault decorators). Host builds only; the board code itself keeps the
# flight rules, as the application it runs.
add_library(aarvis_bsp_host_sim STATIC board.cpp)
add_library(aarvis::bsp_host_sim ALIAS aarvis_bsp_host_sim)
target_include_directories(aarvis_bsp_host_sim PUBLIC include)
target_link_libraries(aarvis_bsp_host_sim PUBLIC aarvis::app aarvis::sim_board aarvis::sim_faults
                                                  aarvis::sim_truth aarvis::hal_linux)
aarvis_flight_rules(aarvis_bsp_host_sim)

add_executable(aarvis-fw main.cpp)
target_link_libraries(aarvis-fw PRIVATE aarvis_bsp_host_sim)
aarvis_flight_rules(aarvis-fw)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(firmware_e2e_tests SOURCES test/firmware_e2e_test.cpp
                  LIBS aarvis_bsp_host_sim aarvis::sim_scene)
  target_compile_definitions(firmware_e2e_tests PRIVATE
    AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}" AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  include(test/scenario_tests.cmake)  # whole-scenario firmware tests (label scenario)
endif()
