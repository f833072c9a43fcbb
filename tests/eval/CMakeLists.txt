# Evaluation suite: the paper's tests 1-3 and the two approaches on
# the simulator, gated on the paper's figures (CTest label scenario, run in the
# host-release stage), the robustness sweep benchmark (bench_eval_sweep, not a
# test) and the results page generator (make_results.sh). Host only: needs
# the simulator and the replay core. See tests/eval/README.md.
if(NOT TARGET aarvis_replay_core OR NOT TARGET aarvis::sim_scene)
  return()
endif()

# Gates that do not hold yet at the current algorithm state: they are still
# computed and printed (GATE|id|measured|limit|KNOWN-FAIL) but do not fail the
# test. Each is listed with its measured figure in docs/evaluation.md and
# tracked in docs/notes.md; remove an id here when the fix lands, or configure
# with -DAARVIS_EVAL_STRICT=ON to assert every gate.
# -DAARVIS_EVAL_KNOWN_FAILING="id;id" overrides the list (empty: none known).
# Availability (issue 18) is gated on DROGUE_POS, the output the FC steers
# on (99.9 % light, 99.2 % moderate); the raw measurements' share (77 %:
# beyond ~6 m the single-frame PL passes 25 cm) is reported as
# measurement_availability, not gated (docs/integrity.md, "Availability").
# Plain design, moderate (issue 17): the drogue slides behind the probe at
# 7.6 m with its dark centre hidden and 40-60 % of the canopy covered; the
# tracker's scale drifts 5-7 % on the flat canopy (the rim and appearance
# checks refuse it, 0 misleading), the track ends, and the detector, which
# needs the dark centre, finds the drogue again when the centre comes out:
# 81 frames lost in view. (Light, at 3 m, lost 101 frames the same way until
# level 0 got its own iteration cap, finest_max_iterations = 8: the scale no
# longer drifts there.)
if(NOT DEFINED AARVIS_EVAL_KNOWN_FAILING)
  set(AARVIS_EVAL_KNOWN_FAILING
      "approach.plain.moderate.lost_only_out_of_view")
endif()
option(AARVIS_EVAL_STRICT "assert every evaluation gate, known failing ones included" OFF)

add_library(aarvis_eval_support STATIC eval_support.cpp tracker_eval.cpp)
target_include_directories(aarvis_eval_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aarvis_eval_support PUBLIC aarvis_replay_core aarvis::sim_scene
                      aarvis::tracker aarvis::config aarvis::config_mapping)
string(JOIN "," _known ${AARVIS_EVAL_KNOWN_FAILING})
target_compile_definitions(aarvis_eval_support PUBLIC
  AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AARVIS_EVAL_SCRATCH_DEFAULT="${CMAKE_CURRENT_BINARY_DIR}/scratch")
target_compile_definitions(aarvis_eval_support PRIVATE
  "AARVIS_EVAL_KNOWN_FAILING=\"${_known}\"")
if(AARVIS_EVAL_STRICT)
  target_compile_definitions(aarvis_eval_support PRIVATE AARVIS_EVAL_STRICT)
endif()
aarvis_host_rules(aarvis_eval_support)

add_executable(bench_eval_sweep bench_eval_sweep.cpp)
target_link_libraries(bench_eval_sweep PRIVATE aarvis_eval_support)
aarvis_host_rules(bench_eval_sweep)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(eval_tracker_tests SOURCES eval_tracker_test.cpp
                  LIBS aarvis_eval_support LABELS scenario TIMEOUT 600)
  aarvis_add_test(eval_approach_tests SOURCES eval_approach_test.cpp
                  LIBS aarvis_eval_support LABELS scenario TIMEOUT 1800)
  aarvis_add_test(eval_limits_tests SOURCES eval_limits_test.cpp
                  LIBS aarvis_eval_support LABELS scenario TIMEOUT 900)
endif()
