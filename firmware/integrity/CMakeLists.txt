# integrity: reason codes and protection levels (docs/integrity.md). Below
# the executive and the pipeline, which both report through it.
add_library(aarvis_integrity STATIC src/faults.cpp src/protection.cpp)
add_library(aarvis::integrity ALIAS aarvis_integrity)
target_include_directories(aarvis_integrity PUBLIC include)
target_link_libraries(aarvis_integrity PUBLIC Eigen3::Eigen)
aarvis_flight_rules(aarvis_integrity)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(integrity_tests SOURCES test/integrity_test.cpp LIBS aarvis::integrity)
endif()
