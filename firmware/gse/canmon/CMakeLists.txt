# aarvis-canmon: host ground-test CAN monitor. Decodes candump logs / stdin /
# SocketCAN with the firmware's own ICD code (aarvis::icd), checks E2E and
# counts lost / repeated / corrupt frames per message; every frame also goes
# through the FC's receiver library (aarvis::icd_rx), whose view it shows
# next to its own. Host only (gse/).
add_library(aarvis_canmon_core STATIC src/candump.cpp src/monitor.cpp src/live.cpp)
target_include_directories(aarvis_canmon_core PUBLIC src)
target_link_libraries(aarvis_canmon_core PUBLIC aarvis::icd aarvis::icd_rx aarvis::integrity)
aarvis_host_rules(aarvis_canmon_core)

add_executable(aarvis-canmon src/main.cpp)
target_link_libraries(aarvis-canmon PRIVATE aarvis_canmon_core)
aarvis_host_rules(aarvis-canmon)
# In the board's package (aarvis, on the target) and, in host builds, the
# ground tools' package (aarvis-ground).
set(canmon_components target)
if(AARVIS_HOST_TOOLS)
  list(APPEND canmon_components ground)
endif()
foreach(c IN LISTS canmon_components)
  install(TARGETS aarvis-canmon RUNTIME DESTINATION bin COMPONENT ${c})
endforeach()
aarvis_man_page(aarvis-canmon COMPONENTS ${canmon_components}
  SUMMARY "decode, check and command the aarvis CAN bus"
  DESCRIPTION "aarvis-canmon decodes candump logs, standard input or a live SocketCAN\ninterface with the firmware's own ICD code, checks the end-to-end\nprotection and counts lost, repeated and corrupt frames per message; it\nalso sends the sensor's COMMAND frames."
  DOCS "docs/ground-test.md, docs/icd.md"
  SEE_ALSO "aarvis-fw(1), candump(1)")

if(AARVIS_BUILD_TESTS AND AARVIS_HOST_TOOLS)
  # aarvis::sim_board: the agreement test with the host-sim board's --can-in parser.
  aarvis_add_test(canmon_tests SOURCES test/canmon_test.cpp LIBS aarvis_canmon_core aarvis::sim_board)
  target_compile_definitions(canmon_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
