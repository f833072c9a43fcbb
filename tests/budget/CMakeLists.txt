# tests/budget: instruction counts per stage (docs/results/target-budget.md).
#   budget_count            the inputs, run through the flight code with the
#                           board's configuration, cut into segments by marks
#   insn_count_plugin.c     the qemu TCG plugin that counts on aarch64 (built
#                           with the host compiler under the cross preset)
#   budget.sh               the one command: builds, counts on both machines,
#                           prints the tables (budget_table.py)
# Host counts come from callgrind (valgrind), no plugin needed.
add_executable(budget_count budget_count.cpp ${PROJECT_SOURCE_DIR}/algo/detector/test/synth.cpp)
target_include_directories(budget_count PRIVATE ${PROJECT_SOURCE_DIR}/algo/detector/test)
target_link_libraries(budget_count PRIVATE aarvis::topology aarvis::config aarvis::config_mapping
                                           aarvis::tracker aarvis::detector)
aarvis_host_rules(budget_count)

if(NOT CMAKE_CROSSCOMPILING AND NOT AARVIS_SANITIZE)
  # The host counter is callgrind; under ASan valgrind cannot run the program.
  find_program(AARVIS_VALGRIND NAMES valgrind)
  if(AARVIS_VALGRIND)
    add_test(NAME budget_callgrind_selftest
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/selftest.sh callgrind ${AARVIS_VALGRIND}
                     $<TARGET_FILE:budget_count>)
    set_tests_properties(budget_callgrind_selftest PROPERTIES LABELS "unit" TIMEOUT 120)
  endif()
endif()

if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  # The plugin is loaded by the host's qemu-aarch64: a host shared object, so
  # the host C compiler builds it, not the cross toolchain.
  find_program(AARVIS_HOST_CC NAMES cc gcc)
  find_program(AARVIS_QEMU_AARCH64 NAMES qemu-aarch64)
  find_program(AARVIS_CROSS_NM NAMES aarch64-linux-gnu-nm)
  if(AARVIS_HOST_CC AND AARVIS_QEMU_AARCH64 AND AARVIS_CROSS_NM)
    set(plugin ${CMAKE_CURRENT_BINARY_DIR}/libinsn_count.so)
    add_custom_command(
      OUTPUT ${plugin}
      COMMAND ${AARVIS_HOST_CC} -std=c11 -O2 -Wall -Wextra -Werror -shared -fPIC
              -o ${plugin} ${CMAKE_CURRENT_SOURCE_DIR}/insn_count_plugin.c
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/insn_count_plugin.c
      COMMENT "qemu plugin libinsn_count.so (host compiler)")
    add_custom_target(insn_count_plugin ALL DEPENDS ${plugin})
    # The plugin counts a loop of a known length (2 instructions x 1e6)
    # within a few instructions: seconds under qemu, no timing.
    add_test(NAME budget_plugin_selftest
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/selftest.sh qemu ${AARVIS_QEMU_AARCH64}
                     ${plugin} $<TARGET_FILE:budget_count> ${AARVIS_CROSS_NM})
    set_tests_properties(budget_plugin_selftest PROPERTIES LABELS "unit" TIMEOUT 120)
  else()
    message(STATUS "budget_plugin_selftest: host cc, qemu-aarch64 or aarch64-linux-gnu-nm missing, skipped")
  endif()
endif()
