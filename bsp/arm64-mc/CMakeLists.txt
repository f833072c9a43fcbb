# arm64-mc: the aarch64 mission computer (hal/linux: V4L2 or libcamera,
# SocketCAN, POSIX clock, real-time set-up, systemd watchdog). Built by
# every preset: the aarch64 one for the target, the host ones for the
# board's init-error tests (this machine has no SocketCAN).
add_library(aarvis_bsp_arm64_mc STATIC board.cpp service_status.cpp)
add_library(aarvis::bsp_arm64_mc ALIAS aarvis_bsp_arm64_mc)
target_include_directories(aarvis_bsp_arm64_mc PUBLIC include)
target_link_libraries(aarvis_bsp_arm64_mc PUBLIC aarvis::app aarvis::hal_linux)
aarvis_flight_rules(aarvis_bsp_arm64_mc)

add_executable(aarvis-fw-arm64-mc main.cpp)
set_target_properties(aarvis-fw-arm64-mc PROPERTIES OUTPUT_NAME aarvis-fw)
target_link_libraries(aarvis-fw-arm64-mc PRIVATE aarvis_bsp_arm64_mc)
aarvis_flight_rules(aarvis-fw-arm64-mc)

# aarvis-fw-libcamera (dynamic on aarch64: its own folder).
if(TARGET aarvis::hal_libcamera)
  add_subdirectory(libcamera)
endif()

# The Debian packages aarvis and aarvis-libcamera (package/, docs/target.md).
include(package/package.cmake)

if(AARVIS_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING AND AARVIS_HOST_TOOLS)
  # The board's init errors (bad values, no libcamera support, no SocketCAN
  # on this machine): exit 1 with a message naming the cause.
  add_test(NAME arm64_mc_board_errors
           COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/board_errors_test.sh
                   $<TARGET_FILE:aarvis-fw-arm64-mc> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/board-errors)
  set_tests_properties(arm64_mc_board_errors PROPERTIES LABELS "unit" TIMEOUT 300)
endif()

if(AARVIS_BUILD_TESTS AND CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  # The firmware ground test: aarvis-fw in the emulated ARM computer on
  # vivid + vcan0, the bus recorded with candump -l, decoded and compared on
  # the host with the host-release build's aarvis-sim, aarvis-replay and
  # aarvis-canmon (this cross build has no host tools). AARVIS_VM_CACHE is
  # hal/linux's (hal_linux_vm).
  set(AARVIS_VM_HOST_BUILD "${PROJECT_SOURCE_DIR}/build/host-release" CACHE PATH
      "host-release build with aarvis-sim, aarvis-replay, aarvis-canmon (VM ground test)")
  add_test(NAME firmware_vm_ground
           COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/firmware_ground_test.sh
                   --deb-build ${CMAKE_BINARY_DIR} --feeder $<TARGET_FILE:vivid_feeder>
                   --rx-fc $<TARGET_FILE:aarvis-rx-fc>
                   --host-build ${AARVIS_VM_HOST_BUILD}
                   --cache ${AARVIS_VM_CACHE} --work ${CMAKE_BINARY_DIR}/vm-ground)
  set_tests_properties(firmware_vm_ground PROPERTIES LABELS "vm" TIMEOUT 600)
endif()

if(AARVIS_BUILD_TESTS)
  # The service side (READY=1, STATUS=, WATCHDOG=1) on a notify socket the
  # test binds; the executive's test doubles come from its test folder.
  aarvis_add_test(arm64_mc_service_tests SOURCES test/service_test.cpp
                  LIBS aarvis_bsp_arm64_mc)
  target_include_directories(arm64_mc_service_tests PRIVATE
                             ${PROJECT_SOURCE_DIR}/firmware/executive/test)
  if(AARVIS_SANITIZE)
    target_compile_options(arm64_mc_service_tests PRIVATE -fno-sanitize=vptr)
  endif()
endif()
