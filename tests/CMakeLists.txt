# Test support shared by every test executable: CppUTest main + allocation guard.
# OBJECT, not STATIC: the guard's __wrap_ definitions must be in every test
# executable whatever the link order (a static archive is scanned once, so a
# library that calls new after it would leave __wrap__Znwm unresolved).
add_library(aarvis_test_support OBJECT support/test_main.cpp support/alloc_guard.cpp)
add_library(aarvis::test_support ALIAS aarvis_test_support)
target_include_directories(aarvis_test_support PUBLIC support)
target_link_libraries(aarvis_test_support PUBLIC aarvis_cpputest ${CMAKE_DL_LIBS})
if(AARVIS_STATIC_EXECUTABLES)
  target_compile_definitions(aarvis_test_support PRIVATE AARVIS_ALLOC_GUARD_WRAP)
  foreach(sym malloc calloc realloc free aligned_alloc memalign posix_memalign valloc pvalloc)
    target_link_options(aarvis_test_support INTERFACE "LINKER:--wrap=${sym}")
  endforeach()
endif()
set(AARVIS_NEW_SYMBOLS _Znwm _Znam _ZnwmRKSt9nothrow_t _ZnamRKSt9nothrow_t
    _ZnwmSt11align_val_t _ZnamSt11align_val_t)
foreach(sym IN LISTS AARVIS_NEW_SYMBOLS)
  target_link_options(aarvis_test_support INTERFACE "LINKER:--wrap=${sym}")
endforeach()
# The guard's own code is built without the optimisation that would fold a
# malloc/free pair away.
target_compile_options(aarvis_test_support PRIVATE -fno-builtin)
# The interposed malloc runs before the sanitizer runtime has set up its
# shadow memory (it is called from inside the runtime's own start-up), so the
# guard itself must not be instrumented.
set_source_files_properties(support/alloc_guard.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-sanitize=all")

aarvis_add_test(alloc_guard_tests SOURCES support/alloc_guard_test.cpp)
target_compile_options(alloc_guard_tests PRIVATE -fno-builtin)

add_subdirectory(flight_rules)

# Static checks of the flight sources: always (cheap).
add_test(NAME lint_flight_path_grep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/flight_path_grep.sh)
set_tests_properties(lint_flight_path_grep PROPERTIES LABELS "lint")
# Layers only point down: upward includes (sources) and upward links
# (the target graph, written at the end of configure by lint/layering.cmake);
# the layer table is at the top of lint/layering.py. Host builds only.
# lint_layering_selftest proves both halves fire, on a small fixture project.
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_CURRENT_SOURCE_DIR}/lint/layering.cmake)
  add_test(NAME lint_layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/layering.py
           --root ${PROJECT_SOURCE_DIR} --targets ${CMAKE_BINARY_DIR}/layering_targets.tsv)
  add_test(NAME lint_layering_selftest COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/layering_selftest.sh
           ${CMAKE_CURRENT_BINARY_DIR}/layering_selftest)
  set_tests_properties(lint_layering lint_layering_selftest PROPERTIES LABELS "lint" TIMEOUT 60)
endif()
if(AARVIS_LINT)
  add_test(NAME lint_clang_tidy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/clang_tidy.sh ${CMAKE_BINARY_DIR})
  add_test(NAME lint_cppcheck COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/cppcheck.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(lint_clang_tidy lint_cppcheck PROPERTIES LABELS "lint" TIMEOUT 1200)
endif()

# Fuzzing (clang libFuzzer, host), stack bound (.su), valgrind memcheck.
add_subdirectory(fuzz)
add_subdirectory(stack)
add_subdirectory(valgrind)
add_subdirectory(budget)   # instruction counts per stage (docs/results/target-budget.md)
add_subdirectory(faults)  # fault injection scenarios, bad-input catalogue
add_subdirectory(vm)      # the VM cache fetch's host test (the VM tests: label vm)

# Evaluation suite (scenario tests, sweep benchmark, results page).
add_subdirectory(eval)
