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
             raw_bad_size candump_canmon candump_can_in fault_script_bad
             # calibration sanity and bounds; calib_tool_*: aarvis-calib (calib-sanity)
             calib_principal_point calib_tool_principal_point calib_field_of_view
             calib_k1_1000 calib_tool_k1_1000 calib_folds calib_duplicate_key
             calib_tool_duplicate_key calib_deep_nesting calib_tool_deep_nesting calib_too_large
             calib_directory calib_tool_directory calib_fifo calib_tool_fifo
             calib_tool_unknown_option calib_tool_extra_argument

             # can-tools (issue 19): CAN log/input, firmware options, config keys, canmon
             can_in_directory can_in_other_interface can_log_empty_path can_log_fifo_no_reader
             config_fifo faults_fifo duration_out_of_range config_interface_blank
             config_interface_too_long config_other_board canmon_base_id_octal
             canmon_command_with_log)
  add_test(NAME bad_input_${case}
           COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
  set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                       TIMEOUT 120)
endforeach()
# sim-tools (issue 19: aarvis-sim output folder and options, truth.csv, templates)
if(TARGET aarvis-template)
  foreach(case sim_out_not_ours sim_out_foreign_frame sim_seed_range sim_duration_range
               sim_duration_nan truth_duplicate_frame template_check_bad_size template_crop_tiny
               template_refused_reason)
    add_test(NAME bad_input_${case}
             COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
    set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                         TIMEOUT 120)
  endforeach()
endif()
# end sim-tools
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
# drogue-model (issue 17): paths.drogue_model files, aarvis-template model
if(TARGET aarvis-template)
  foreach(case model_missing model_other_drogue model_bad_polarity model_edge_at_rim
               template_model_bad_diameter template_model_not_written)
    add_test(NAME bad_input_${case}
             COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
    set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                         TIMEOUT 120)
  endforeach()
endif()
# ---- sim-designs (issue 17 item 3): aarvis-sim --design, --sky, --k1
foreach(case sim_design_unknown sim_sky_unknown sim_k1_range sim_k1_folds)
  add_test(NAME bad_input_${case}
           COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
  set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                       TIMEOUT 120)
endforeach()
# ---- end sim-designs
# ---- recorder (issue 20 item 3): [recorder], aarvis-replay --recording
foreach(case recorder_dir_is_file recorder_total_below_segment recording_empty
             recording_not_a_recording recording_truncated recording_crc)
  add_test(NAME bad_input_${case}
           COMMAND ${BAD_INPUT_SH} ${case} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${BAD_INPUT_WORK})
  set_tests_properties(bad_input_${case} PROPERTIES FIXTURES_REQUIRED bad_input LABELS "unit"
                       TIMEOUT 120)
endforeach()
# ---- end recorder
