# aarvis-replay: the off-line mode. Plays a recorded sequence (PGM frames or
# a raw Y8 stream) through the flight firmware itself (aarvis::app on the
# host-sim board of bsp/host-sim, lock-step) and writes frames.csv, a summary against truth,
# overlay PNGs, gnuplot plots and report.md. Host only (gse/).
add_library(aarvis_replay_core STATIC src/replay.cpp src/report.cpp src/frames_csv.cpp src/out_dir.cpp src/recording.cpp
                                      src/integrity_report.cpp)
target_include_directories(aarvis_replay_core PUBLIC src)
target_link_libraries(aarvis_replay_core PUBLIC aarvis::bsp_host_sim aarvis::sim_scene aarvis_gse_png)
target_compile_definitions(aarvis_replay_core PRIVATE AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
aarvis_host_rules(aarvis_replay_core)

add_executable(aarvis-replay src/main.cpp)
target_link_libraries(aarvis-replay PRIVATE aarvis_replay_core)
aarvis_host_rules(aarvis-replay)

# The ground tools' package (aarvis-ground, docs/building.md).
install(TARGETS aarvis-replay RUNTIME DESTINATION bin COMPONENT ground)
aarvis_man_page(aarvis-replay COMPONENTS ground
  SUMMARY "run the aarvis flight pipeline on recorded or simulated frames"
  DESCRIPTION "aarvis-replay plays a scenario folder or a raw Y8 recording through the\nflight firmware itself, cycle by cycle, and reports what the sensor\nmeasured and sent; with --recording it plays a flight recording of\naarvis-fw and compares the CAN frames it sends with the recorded ones\nbit for bit."
  DOCS "docs/ground-test.md")

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(replay_tests SOURCES test/replay_test.cpp test/integrity_report_test.cpp
                  test/recording_test.cpp
                  LIBS aarvis_replay_core)
  target_compile_definitions(replay_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
                             AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
