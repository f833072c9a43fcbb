# pipeline: the paper's fig. 5 joined into one cycle's work for the executive
# (detector -> template init -> HMPMR-ICIA tracker -> pose).
add_library(aarvis_pipeline STATIC src/drogue_pipeline.cpp src/appearance_monitor.cpp
                                   src/probe_outline_monitor.cpp src/probe_zoom_check.cpp)
add_library(aarvis::pipeline ALIAS aarvis_pipeline)
target_include_directories(aarvis_pipeline PUBLIC include)
target_link_libraries(aarvis_pipeline PUBLIC aarvis::detector aarvis::tracker aarvis::pose
                      aarvis::executive aarvis::integrity aarvis::hal)
aarvis_flight_rules(aarvis_pipeline)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(appearance_monitor_tests SOURCES test/appearance_monitor_test.cpp
                  LIBS aarvis::pipeline)
  aarvis_add_test(probe_outline_monitor_tests SOURCES test/probe_outline_monitor_test.cpp
                  LIBS aarvis::pipeline)
endif()

# The scenario tests fly simulator scenarios, so they exist only where the simulator is
# built (host). Label scenario: they render and process hundreds of frames.
if(AARVIS_BUILD_TESTS AND AARVIS_HOST_TOOLS)
  aarvis_add_test(pipeline_tests SOURCES test/drogue_pipeline_test.cpp
                  LIBS aarvis::pipeline aarvis::sim_scene LABELS scenario TIMEOUT 600)
endif()
