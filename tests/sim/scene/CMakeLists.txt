# tests/sim/scene: the refuelling scenario simulator (host only).
#   library aarvis::sim_scene  trajectories, Dryden turbulence, receiver +
#                              LQR, synthetic camera, scenario writer
#   aarvis-sim                 writes scenario directories (app/)
#   bench_sim                  rendering throughput (bench/)
#   sim_design_pictures        the design pictures of docs/simulator.md (tools/)
file(GLOB sim_scene_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aarvis_sim_scene STATIC ${sim_scene_sources})
add_library(aarvis::sim_scene ALIAS aarvis_sim_scene)
target_include_directories(aarvis_sim_scene PUBLIC include)
target_link_libraries(aarvis_sim_scene PUBLIC aarvis::imaging aarvis::pose aarvis::io aarvis::sim_truth
                                               aarvis::calibration aarvis::config
                                               Eigen3::Eigen)
aarvis_host_rules(aarvis_sim_scene)
# Host code: dynamic-size Eigen (LQR, matrix exponentials) is allowed here;
# aarvis::pose puts EIGEN_NO_MALLOC on its users, so take it off again.
target_compile_options(aarvis_sim_scene PUBLIC -UEIGEN_NO_MALLOC)

add_executable(aarvis-sim app/main.cpp)
target_link_libraries(aarvis-sim PRIVATE aarvis::sim_scene)
aarvis_host_rules(aarvis-sim)
# A ground tool too: it renders the scenarios aarvis-replay plays
# (docs/ground-test.md), so it is in the ground tools' package.
install(TARGETS aarvis-sim RUNTIME DESTINATION bin COMPONENT ground)
aarvis_man_page(aarvis-sim COMPONENTS ground
  SUMMARY "render aarvis refuelling scenarios"
  DESCRIPTION "aarvis-sim renders a probe-and-drogue refuelling scenario (trajectories,\nturbulence, the synthetic camera) into a folder of frames with its\ncalibration, probe mask, templates and truth, for aarvis-replay(1)."
  DOCS "docs/simulator.md"
  SEE_ALSO "aarvis-replay(1)")

# The design pictures of docs/simulator.md (tools/).
add_executable(sim_design_pictures tools/design_pictures.cpp)
target_link_libraries(sim_design_pictures PRIVATE aarvis::sim_scene aarvis_gse_png)
aarvis_host_rules(sim_design_pictures)

add_executable(bench_sim bench/bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE aarvis::sim_scene)
aarvis_host_rules(bench_sim)

if(AARVIS_BUILD_TESTS)
  # Fast model and rendering tests (unit, a few seconds under ASan) and the
  # long-run statistics and whole-scenario tests (scenario, host-release).
  aarvis_add_test(sim_scene_tests
    SOURCES test/dryden_test.cpp test/receiver_test.cpp test/render_test.cpp test/writer_test.cpp
            test/standard_frames_test.cpp test/design_test.cpp
    LIBS aarvis::sim_scene)
  target_compile_definitions(sim_scene_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
  aarvis_add_test(sim_scenario_tests
    SOURCES test/dryden_statistics_test.cpp test/scenario_test.cpp
    LIBS aarvis::sim_scene LABELS scenario TIMEOUT 600)
  target_compile_definitions(sim_scenario_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
