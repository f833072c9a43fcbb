# Flight-path rules, applied by the build (see docs/building.md).
#
# aarvis_flight_rules(<target>) puts a target on the flight path:
#  - no exceptions, no RTTI: a `throw`, `try` or `dynamic_cast` fails to compile;
#  - the strict warning set, as errors;
#  - EIGEN_NO_MALLOC: any heap allocation inside Eigen asserts (debug builds),
#    and the lint test forbids dynamic-size Eigen types in flight sources.
# Host-only targets (simulator, ground tools) do not call it.

set(AARVIS_FLIGHT_FLAGS
  -fno-exceptions -fno-rtti
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
  -Wdouble-promotion -Wcast-align -Wnull-dereference -Werror)

function(aarvis_flight_rules target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_compile_definitions(${target} INTERFACE EIGEN_NO_MALLOC)
  else()
    target_compile_options(${target} PRIVATE ${AARVIS_FLIGHT_FLAGS})
    target_compile_definitions(${target} PUBLIC EIGEN_NO_MALLOC)
    # Stack usage per function, checked against a bound by tests/stack.
    target_compile_options(${target} PRIVATE -fstack-usage)
  endif()
  set_property(GLOBAL APPEND PROPERTY AARVIS_FLIGHT_TARGETS ${target})
endfunction()

# Host-side code still gets warnings, but may use exceptions and the heap.
set(AARVIS_HOST_FLAGS -Wall -Wextra -Wpedantic -Wshadow)
function(aarvis_host_rules target)
  target_compile_options(${target} PRIVATE ${AARVIS_HOST_FLAGS})
endfunction()
