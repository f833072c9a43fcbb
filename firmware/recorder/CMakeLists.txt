# recorder: the flight recorder (README.md). Taps on the board's devices fill
# a fixed ring per cycle; a writer thread writes framed, CRC-checked records
# into size-capped segment files; the reader checks them record by record
# (aarvis-replay --recording, the tests).
find_package(Threads REQUIRED)
add_library(aarvis_recorder STATIC src/format.cpp src/recorder.cpp src/reader.cpp)
add_library(aarvis::recorder ALIAS aarvis_recorder)
target_include_directories(aarvis_recorder PUBLIC include)
target_link_libraries(aarvis_recorder PUBLIC aarvis::executive aarvis::hal aarvis::io
                                              aarvis::tracker Threads::Threads)
aarvis_flight_rules(aarvis_recorder)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(recorder_tests SOURCES test/recorder_test.cpp LIBS aarvis::recorder)
  target_compile_definitions(recorder_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()

# The figures (README.md): bytes per second per mode, the writer's rate, the
# longest writer stall absorbed. A benchmark that prints, not a test.
if(AARVIS_HOST_TOOLS OR NOT CMAKE_CROSSCOMPILING)
  add_executable(recorder_bench tools/recorder_bench.cpp)
  target_link_libraries(recorder_bench PRIVATE aarvis::recorder)
  aarvis_host_rules(recorder_bench)
endif()
