# Third-party DBC check: docs/aarvis.dbc must load in an independent
# DBC decoder from the npm registry (candied, pinned by package-lock.json) and
# decode the frames aarvis::icd encodes to the values aarvis::icd decodes.
# Host builds only (node does not run in the aarch64 test stage); added by
# firmware/icd/CMakeLists.txt. Tests (label dbc), as CTest fixtures:
#   dbc_npm_install  npm ci into <build>/tests/dbc/npm (skipped when current)
#   dbc_vectors      icd_dbc_vectors writes the encoded frames + decoded values
#   dbc_candied      node check_dbc.js compares
#   dbc_icd_doc      node check_icd_doc.js: docs/icd.md's tables against the
#                    DBC, and its warnings about candied against candied
#   dbc_rx_tables    icd_rx_tables + node check_rx_tables.js: the C receiver
#                    library's message and signal tables against the DBC
add_executable(icd_dbc_vectors dbc_vectors.cpp)
target_link_libraries(icd_dbc_vectors PRIVATE aarvis::icd aarvis::icd_rx)
aarvis_host_rules(icd_dbc_vectors)

add_executable(icd_log_vectors log_vectors.cpp)
target_link_libraries(icd_log_vectors PRIVATE aarvis::icd aarvis::icd_rx aarvis::sim_board)
aarvis_host_rules(icd_log_vectors)

add_executable(icd_rx_tables rx_tables.cpp)
target_link_libraries(icd_rx_tables PRIVATE aarvis::icd_rx)
aarvis_host_rules(icd_rx_tables)

set(dbc_npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(dbc_vectors_file ${CMAKE_CURRENT_BINARY_DIR}/icd_vectors.jsonl)
find_program(AARVIS_NODE node)

add_test(NAME dbc_npm_install
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_setup.sh ${dbc_npm_dir})
add_test(NAME dbc_vectors COMMAND icd_dbc_vectors ${dbc_vectors_file})
if(AARVIS_NODE)
  add_test(NAME dbc_candied
           COMMAND ${AARVIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.js
                   ${PROJECT_SOURCE_DIR}/docs/aarvis.dbc ${dbc_vectors_file} ${dbc_npm_dir})
  add_test(NAME dbc_icd_doc
           COMMAND ${AARVIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_icd_doc.js
                   ${PROJECT_SOURCE_DIR}/docs/icd.md ${PROJECT_SOURCE_DIR}/docs/aarvis.dbc
                   ${dbc_npm_dir})
  set_tests_properties(dbc_icd_doc PROPERTIES LABELS dbc FIXTURES_REQUIRED dbc_npm)
  set(rx_tables_file ${CMAKE_CURRENT_BINARY_DIR}/rx_tables.json)
  add_test(NAME dbc_rx_tables_write COMMAND icd_rx_tables ${rx_tables_file})
  add_test(NAME dbc_rx_tables
           COMMAND ${AARVIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_rx_tables.js
                   ${PROJECT_SOURCE_DIR}/docs/aarvis.dbc ${rx_tables_file} ${dbc_npm_dir})
  set_tests_properties(dbc_rx_tables_write PROPERTIES LABELS dbc FIXTURES_SETUP dbc_rx)
  set_tests_properties(dbc_rx_tables PROPERTIES LABELS dbc FIXTURES_REQUIRED "dbc_npm;dbc_rx")
  # The same check on real traffic: a log the host-sim firmware recorded
  # (record_log.sh), every frame through the receiver library in sequence
  # (icd_log_vectors), then candied against the library's readings. Release
  # only: lock-step counts the compute time, and the Debug+ASan firmware's
  # ~90 ms cycles would skip most frames (25 cycles instead of 90).
  set(dbc_log_dir ${CMAKE_CURRENT_BINARY_DIR}/log)
  add_test(NAME dbc_log_record
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/record_log.sh $<TARGET_FILE:aarvis-sim>
                   $<TARGET_FILE:aarvis-fw> ${PROJECT_SOURCE_DIR} ${dbc_log_dir})
  add_test(NAME dbc_log_vectors
           COMMAND icd_log_vectors ${dbc_log_dir}/bus.log ${dbc_log_dir}/log_vectors.jsonl)
  add_test(NAME dbc_candied_log
           COMMAND ${AARVIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc.js
                   ${PROJECT_SOURCE_DIR}/docs/aarvis.dbc ${dbc_log_dir}/log_vectors.jsonl
                   ${dbc_npm_dir} --log)
  set_tests_properties(dbc_log_record PROPERTIES LABELS "dbc;release-only" FIXTURES_SETUP dbc_log
                                                 TIMEOUT 300)
  set_tests_properties(dbc_log_vectors PROPERTIES LABELS "dbc;release-only" FIXTURES_REQUIRED dbc_log
                                                  FIXTURES_SETUP dbc_log_vec)
  set_tests_properties(dbc_candied_log PROPERTIES LABELS "dbc;release-only"
                                                  FIXTURES_REQUIRED "dbc_npm;dbc_log_vec")
else()
  # Fail loudly rather than skip: the DBC check is part of the suite.
  add_test(NAME dbc_candied COMMAND ${CMAKE_COMMAND} -E echo
           "dbc_candied: node not found; run toolchains/bootstrap-debian12.sh")
  set_tests_properties(dbc_candied PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(dbc_npm_install PROPERTIES LABELS dbc FIXTURES_SETUP dbc_npm TIMEOUT 300)
set_tests_properties(dbc_vectors PROPERTIES LABELS dbc FIXTURES_SETUP dbc_vec)
set_tests_properties(dbc_candied PROPERTIES LABELS dbc FIXTURES_REQUIRED "dbc_npm;dbc_vec")
