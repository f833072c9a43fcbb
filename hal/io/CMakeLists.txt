# hal/io: the small util layer under the boards and tools: init-time file
# readers shared by the firmware, the simulator and the ground tools (PGM
# frames/templates/masks, the template bank, error text). They read into
# caller-provided fixed storage and report errors in a fixed text buffer, so
# they need no heap of their own. Sources and tests are globbed.
file(GLOB io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aarvis_io STATIC ${io_sources})
add_library(aarvis::io ALIAS aarvis_io)
target_include_directories(aarvis_io PUBLIC include)
target_link_libraries(aarvis_io PUBLIC aarvis::imaging)
aarvis_flight_rules(aarvis_io)

if(AARVIS_BUILD_TESTS)
  file(GLOB io_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp)
  aarvis_add_test(io_tests SOURCES ${io_tests} LIBS aarvis::io)
  target_compile_definitions(io_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
endif()
