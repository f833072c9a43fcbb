# truth: the one truth.csv reader (sim::TruthTable): the firmware's RMSE on
# the host-sim board, aarvis-replay and the evaluation suite read a
# scenario's ground truth through it. Its own small library (io only, no
# Eigen), so the host-sim board links it without the world model.
add_library(aarvis_sim_truth STATIC src/truth_table.cpp)
add_library(aarvis::sim_truth ALIAS aarvis_sim_truth)
target_include_directories(aarvis_sim_truth PUBLIC include)
target_link_libraries(aarvis_sim_truth PUBLIC aarvis::io)
aarvis_host_rules(aarvis_sim_truth)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(sim_truth_tests SOURCES test/truth_table_test.cpp LIBS aarvis::sim_truth)
  target_compile_definitions(sim_truth_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
