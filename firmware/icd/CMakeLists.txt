# icd: the aarvis CAN interface (docs/icd.md, docs/aarvis.dbc): E2E protection
# (CRC-8H2F + data ID + alive counter), encoders/decoders of every message,
# the receiver-side E2E checker and the COMMAND validator. Flight path: no
# heap, no exceptions. Sources and tests are globbed.
file(GLOB icd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aarvis_icd STATIC ${icd_sources})
add_library(aarvis::icd ALIAS aarvis_icd)
target_include_directories(aarvis_icd PUBLIC include)
target_link_libraries(aarvis_icd PUBLIC aarvis::hal)
aarvis_flight_rules(aarvis_icd)

# The flight controller's receiver library (receiver/, docs/icd.md "The
# receiver library"): C99, one header and one source, for integrators to
# compile into their FC. -mgeneral-regs-only makes any floating-point code a
# compile error (gcc, x86-64 and aarch64): "no floats required" is checked.
add_library(aarvis_icd_rx STATIC receiver/src/aarvis_rx.c)
add_library(aarvis::icd_rx ALIAS aarvis_icd_rx)
target_include_directories(aarvis_icd_rx PUBLIC receiver/include)
set_target_properties(aarvis_icd_rx PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                               C_EXTENSIONS OFF)
target_compile_options(aarvis_icd_rx PRIVATE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wdouble-promotion
  -Wcast-align -Wnull-dereference -Wstrict-prototypes -Werror -mgeneral-regs-only
  -fstack-usage)

# aarvis-rx-fc: a flight controller's receive side on Linux SocketCAN, built
# on the receiver library alone (receiver/example): TIME_SYNC from its own
# clock, every frame fed, the output and the E2E counts logged. Its users are
# integrators reading it and the VM ground test running it beside aarvis-fw.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(aarvis-rx-fc receiver/example/aarvis_rx_fc.c)
  target_link_libraries(aarvis-rx-fc PRIVATE aarvis::icd_rx)
  set_target_properties(aarvis-rx-fc PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
  target_compile_options(aarvis-rx-fc PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Werror)
  target_compile_definitions(aarvis-rx-fc PRIVATE _GNU_SOURCE)  # MSG_CONFIRM, cmsg
endif()

if(AARVIS_BUILD_TESTS)
  file(GLOB icd_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp)
  aarvis_add_test(icd_tests SOURCES ${icd_tests} LIBS aarvis::icd aarvis::icd_rx)

  # The DBC check against a third-party decoder (npm `candied`) runs node, so
  # it is registered in host builds only (label dbc).
  if(NOT CMAKE_CROSSCOMPILING AND AARVIS_HOST_TOOLS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/dbc/CMakeLists.txt)
    add_subdirectory(${PROJECT_SOURCE_DIR}/tests/dbc ${CMAKE_BINARY_DIR}/tests/dbc)
  endif()
endif()
