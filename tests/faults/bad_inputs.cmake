# The bad-input catalogue: one CTest test per broken input, each running the
# real executable through bad_input.sh (named error, non-zero exit that is
# not a crash, no sanitizer report, no loop started). The base scenario is
# rendered once by the fixture bad_input_setup.
if(NOT (TARGET aarvis-fw AND TARGET aarvis-sim AND TARGET aarvis-replay AND TARGET aarvis-canmon))
  return()
endif()
set(BAD_INPUT_WORK ${CMAKE_CURRENT_BINARY_DIR}/bad_input)
set(BAD_INPUT_SH ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh)
add_test(NAME bad_input_setup
         COMMAND ${BAD_INPUT_SH} setup ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
set_tests_properties(bad_input_setup PROPERTIES FIXTURES_SETUP bad_input LABELS "unit" TIMEOUT 120)
foreach(case config_missing_key config_unknown_key config_wrong_type config_nan
             config_out_of_range config_tomlpp_assert config_missing_file calib_singular
             mask_wrong_size templates_empty template_too_large pgm_truncated pgm_garbage
             raw_bad_size candump_canmon candump_can_in fault_script_bad)
  add_test(NAME bad_input_${case}
           COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
  set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                       TIMEOUT 120)
endforeach()
# ---- replay-safety: aarvis-replay's output folder, frame folders, the one
# PGM reader, raw streams, messages (issue 19 items 1, 3, 5-9, 12, 14, 20).
foreach(case replay_out_foreign replay_out_overlaps_input replay_rerun_failed fw_frame_gap
             replay_frame_gap replay_frames_from_1 fw_frame_loop fw_frame_fifo fw_template_fifo
             replay_mask_fifo replay_plain_fifo pgm_plus_width pgm_crlf pgm_maxval_1 raw_yuyv
             replay_no_width replay_width_huge replay_max_overlays replay_mask_named replay_sigint)
  add_test(NAME bad_input_${case}
           COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
  set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                       TIMEOUT 120)
endforeach()
# ---- end replay-safety
