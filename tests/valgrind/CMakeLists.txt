# valgrind memcheck of a short lock-step firmware run. Registered
# in uninstrumented host builds only (ASan binaries cannot run under
# valgrind; the cross build has no valgrind); labels valgrind and
# release-only, so the host-release stage of tests/run_all.sh runs it.
find_program(AARVIS_VALGRIND valgrind)
if(NOT CMAKE_CROSSCOMPILING AND NOT AARVIS_SANITIZE AND AARVIS_VALGRIND
   AND TARGET aarvis-fw AND TARGET aarvis-sim)
  add_test(NAME valgrind_firmware_lockstep
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/memcheck.sh $<TARGET_FILE:aarvis-sim>
                   $<TARGET_FILE:aarvis-fw> ${CMAKE_CURRENT_BINARY_DIR}/memcheck)
  set_tests_properties(valgrind_firmware_lockstep PROPERTIES LABELS "valgrind;release-only" TIMEOUT 300)
endif()
