# Fault injection scenario tests (host-sim board, lock-step, label
# scenario: host-release stage) and the bad-input catalogue (label unit:
# every host build; each runs a real executable or a loader and expects a
# named error and a non-zero exit before any loop starts). docs/faults.md.
if(NOT AARVIS_BUILD_TESTS OR NOT TARGET aarvis::bsp_host_sim)
  return()
endif()

aarvis_add_test(fault_scenario_tests SOURCES fault_scenario_test.cpp
                LIBS aarvis::bsp_host_sim aarvis::sim_scene LABELS scenario TIMEOUT 900)
target_compile_definitions(fault_scenario_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")

include(bad_inputs.cmake)

# The corrupt-input catalogue: altered frames replayed through the firmware,
# no hazardously misleading output (label integrity; docs/faults.md).
add_subdirectory(corrupt)
