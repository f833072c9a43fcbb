# CppUTest from Debian. Debian's CppUTest 4.0-2 CMake package config points at
# wrong paths, so find the header and the static libraries directly; with the
# aarch64 toolchain CMAKE_LIBRARY_ARCHITECTURE picks the arm64 multiarch copy.
find_path(CPPUTEST_INCLUDE_DIR CppUTest/TestHarness.h REQUIRED)
find_library(CPPUTEST_LIBRARY NAMES libCppUTest.a CppUTest REQUIRED)
find_library(CPPUTEST_EXT_LIBRARY NAMES libCppUTestExt.a CppUTestExt REQUIRED)

add_library(aarvis_cpputest INTERFACE)
target_include_directories(aarvis_cpputest SYSTEM INTERFACE ${CPPUTEST_INCLUDE_DIR})
target_link_libraries(aarvis_cpputest INTERFACE ${CPPUTEST_EXT_LIBRARY} ${CPPUTEST_LIBRARY})

# aarvis_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
# builds a CppUTest executable with the shared main and the allocation guard,
# and registers it in CTest. Memory-leak detection stays on (CppUTest default).
function(aarvis_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE aarvis::test_support ${T_LIBS})
  aarvis_host_rules(${name})
  add_test(NAME ${name} COMMAND ${name} -c)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()
