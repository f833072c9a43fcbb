# Stack bound of the flight code: check_stack.py reads the .su
# files that -fstack-usage writes for the flight targets and fails if a frame
# exceeds 16 KiB or is unbounded (dynamic). It runs on the uninstrumented
# host build (host-release): ASan's redzones inflate every frame of the
# sanitized build (Detector::add_template is 90 KB there, a few KB without),
# so that build would measure the sanitizer, not the flight code.
if(NOT CMAKE_CROSSCOMPILING AND NOT AARVIS_SANITIZE)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  set(AARVIS_STACK_BOUND 16384 CACHE STRING "stack bound per flight-path function, bytes")
  add_test(NAME stack_bound
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_stack.py
                   ${CMAKE_BINARY_DIR} --bound ${AARVIS_STACK_BOUND})
  set_tests_properties(stack_bound PROPERTIES LABELS "lint;release-only")
endif()
