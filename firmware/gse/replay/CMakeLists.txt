# aarvis-replay: the off-line mode. Plays a recorded sequence (PGM frames or
# a raw Y8 stream) through the flight firmware itself (aarvis_fw_app on the
# host-sim board, lock-step) and writes frames.csv, a summary against truth,
# overlay PNGs, gnuplot plots and report.md. Host only (gse/).
if(NOT TARGET aarvis::sim_board)
  return()
endif()
add_library(aarvis_replay_core STATIC src/replay.cpp src/png_writer.cpp)
target_include_directories(aarvis_replay_core PUBLIC src)
target_link_libraries(aarvis_replay_core PUBLIC aarvis_fw_app aarvis::sim_board)
target_compile_definitions(aarvis_replay_core PRIVATE AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
aarvis_host_rules(aarvis_replay_core)

add_executable(aarvis-replay src/main.cpp)
target_link_libraries(aarvis-replay PRIVATE aarvis_replay_core)
aarvis_host_rules(aarvis-replay)

if(AARVIS_BUILD_TESTS AND TARGET aarvis::sim_scene)
  aarvis_add_test(replay_tests SOURCES test/replay_test.cpp
                  LIBS aarvis_replay_core aarvis::sim_scene aarvis::sim_board)
  target_compile_definitions(replay_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
