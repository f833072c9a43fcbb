# tests/vm: the emulated-ARM VM tests' scripts. The VM tests themselves are
# registered beside what they test (hal/linux, hal/linux/src/libcamera,
# bsp/arm64-mc; label vm, aarch64 build). Here: the host test of the shared
# VM cache's fetch (two fetches at once take turns; fake apt tools, no
# network), which runs in every host build.
if(AARVIS_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME vm_fetch_lock
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fetch_lock_test.sh ${CMAKE_CURRENT_BINARY_DIR}/fetch_lock)
  set_tests_properties(vm_fetch_lock PROPERTIES LABELS "unit" TIMEOUT 120)
endif()
