# tracker: HMPMR-ICIA drogue tracking (paper sections 4.2 and 4.4).
add_library(aarvis_tracker STATIC src/tracker.cpp)
add_library(aarvis::tracker ALIAS aarvis_tracker)
target_include_directories(aarvis_tracker PUBLIC include)
target_link_libraries(aarvis_tracker PUBLIC aarvis::imaging)
aarvis_flight_rules(aarvis_tracker)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(tracker_tests
    SOURCES test/tracker_test.cpp test/drogue_render.cpp
    LIBS aarvis::tracker)
  target_include_directories(tracker_tests PRIVATE test)
  # 640x480 scenarios: host-release only.
  aarvis_add_test(tracker_scenario_tests
    SOURCES test/tracker_scenario_test.cpp test/drogue_render.cpp
    LIBS aarvis::tracker LABELS scenario TIMEOUT 600)
endif()

# Benchmark (not a test): convergence frequency and per-frame time.
add_executable(bench_tracker tools/bench_tracker.cpp test/drogue_render.cpp)
target_include_directories(bench_tracker PRIVATE test)
target_link_libraries(bench_tracker PRIVATE aarvis::tracker)
aarvis_host_rules(bench_tracker)
add_subdirectory(bench)  # OpenCV side-by-side benchmark (host only, optional)
