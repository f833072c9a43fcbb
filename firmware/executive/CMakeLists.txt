# executive: the 60 Hz rate group (absolute deadlines, slip counting, timing
# histograms), the drogue position Kalman filter, the CycleWork interface the
# vision pipeline (firmware/pipeline) implements.
add_library(aarvis_executive STATIC
  src/executive.cpp
  src/kalman.cpp)
add_library(aarvis::executive ALIAS aarvis_executive)
target_include_directories(aarvis_executive PUBLIC include)
target_link_libraries(aarvis_executive PUBLIC aarvis::hal aarvis::integrity Eigen3::Eigen)
aarvis_flight_rules(aarvis_executive)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(executive_tests
    SOURCES test/histogram_test.cpp test/kalman_test.cpp test/executive_test.cpp
            test/executive_integrity_test.cpp
    LIBS aarvis::executive)
endif()
