# Proof that the build enforces the flight-path rules: each probe is built with
# the flight flags; the tests pass only when the forbidden construct is refused.
function(flight_probe name)
  add_executable(${name} EXCLUDE_FROM_ALL ${name}.cpp)
  target_link_libraries(${name} PRIVATE Eigen3::Eigen)
  aarvis_flight_rules(${name})
endfunction()

foreach(probe control_probe throw_probe rtti_probe eigen_malloc_probe)
  flight_probe(${probe})
endforeach()

set(build_cmd ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target)
add_test(NAME flight_rules_control_compiles COMMAND ${build_cmd} control_probe)
add_test(NAME flight_rules_reject_throw COMMAND ${build_cmd} throw_probe)
add_test(NAME flight_rules_reject_rtti COMMAND ${build_cmd} rtti_probe)
set_tests_properties(flight_rules_reject_throw flight_rules_reject_rtti PROPERTIES WILL_FAIL TRUE)
# Probes are built by the test itself; keep them from racing each other.
set_tests_properties(flight_rules_control_compiles flight_rules_reject_throw
  flight_rules_reject_rtti PROPERTIES LABELS "unit;rules" RESOURCE_LOCK build_tree)

# The runtime probe needs assertions on (not in NDEBUG builds).
string(TOUPPER "${CMAKE_BUILD_TYPE}" bt)
if(NOT "${CMAKE_CXX_FLAGS_${bt}}" MATCHES "NDEBUG")
  add_test(NAME flight_rules_eigen_no_malloc_build COMMAND ${build_cmd} eigen_malloc_probe)
  set_tests_properties(flight_rules_eigen_no_malloc_build PROPERTIES
    LABELS "unit;rules" RESOURCE_LOCK build_tree FIXTURES_SETUP eigen_probe)
  add_test(NAME flight_rules_eigen_no_malloc_aborts COMMAND ${CMAKE_COMMAND}
    "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}" -DPROBE=$<TARGET_FILE:eigen_malloc_probe>
    "-DEXPECT=heap allocation is forbidden (EIGEN_NO_MALLOC"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_abort.cmake)
  set_tests_properties(flight_rules_eigen_no_malloc_aborts PROPERTIES
    LABELS "unit;rules" FIXTURES_REQUIRED eigen_probe)
endif()
