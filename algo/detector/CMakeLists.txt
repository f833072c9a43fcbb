# detector: drogue detection (paper 4.3). NCC template matching on
# half-resolution Sobel edge images (coarse-to-fine, bounded work), dark-centre
# verification with fixed-capacity region tables, whole-image fallback, and a
# partial-contour path for centres occluded by the probe.
add_library(aarvis_detector STATIC src/detector.cpp src/regions.cpp src/edge_refine.cpp
            src/drogue_model.cpp src/scale_fit.cpp)
add_library(aarvis::detector ALIAS aarvis_detector)
target_include_directories(aarvis_detector PUBLIC include)
target_link_libraries(aarvis_detector PUBLIC aarvis::imaging Eigen3::Eigen)
aarvis_flight_rules(aarvis_detector)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(detector_tests SOURCES test/detector_test.cpp test/regions_test.cpp test/edge_refine_test.cpp test/scale_fit_test.cpp test/synth.cpp
                  LIBS aarvis::detector)
  aarvis_add_test(detector_scenario_tests SOURCES test/detector_scenario_test.cpp test/synth.cpp
                  LIBS aarvis::detector LABELS scenario TIMEOUT 900)
endif()

# Benchmark (not a test): worst-case and median detection time.
add_executable(bench_detector tools/bench_detector.cpp test/synth.cpp)
target_include_directories(bench_detector PRIVATE test)
target_link_libraries(bench_detector PRIVATE aarvis::detector)
aarvis_host_rules(bench_detector)
# Every field of detect()'s result on fixed frames, floats in hex: results
# before and after a change that must not change them (README "Checking").
add_executable(detector_dump tools/detector_dump.cpp test/synth.cpp)
target_include_directories(detector_dump PRIVATE test)
target_link_libraries(detector_dump PRIVATE aarvis::detector)
aarvis_host_rules(detector_dump)
add_subdirectory(bench)  # OpenCV side-by-side benchmark (host only, optional)
