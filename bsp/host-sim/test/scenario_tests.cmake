# Whole-scenario firmware tests (the acceptance runs), included from
# bsp/host-sim/CMakeLists.txt. Label scenario: host-release stage only.
# AARVIS_TEST_LIGHT_NO_LOSS: the check that the light scenario never declares
# the drogue lost while it is in view (passes since the tracker/pipeline fixes
# of f0c18c0; set OFF only to park a known regression, and say so).
option(AARVIS_TEST_LIGHT_NO_LOSS
       "Build the check that the light scenario never declares the drogue lost while in view" ON)
if(AARVIS_BUILD_TESTS)
  aarvis_add_test(firmware_light_scenario_tests SOURCES test/firmware_light_scenario_test.cpp
                  LIBS aarvis_bsp_host_sim aarvis::sim_scene LABELS scenario TIMEOUT 900)
  target_compile_definitions(firmware_light_scenario_tests PRIVATE
    AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
  if(AARVIS_TEST_LIGHT_NO_LOSS)
    target_compile_definitions(firmware_light_scenario_tests PRIVATE AARVIS_TEST_LIGHT_NO_LOSS)
  endif()
endif()
