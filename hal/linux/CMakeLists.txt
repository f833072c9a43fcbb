# hal/linux: the Linux board drivers (flight path): V4L2 camera, SocketCAN
# bus, POSIX clock, real-time set-up, systemd watchdog (sd_notify). Built for
# every preset (sources by glob): the host build runs the unit tests that
# need no kernel support (this build machine has no AF_CAN and no video
# devices); the aarch64 build also makes
# hal_linux_vm_check, the program the emulated-ARM VM test runs against
# Debian's real vcan and vivid drivers (tests/vm/).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
file(GLOB hal_linux_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(aarvis_hal_linux STATIC ${hal_linux_sources})
add_library(aarvis::hal_linux ALIAS aarvis_hal_linux)
target_include_directories(aarvis_hal_linux PUBLIC include)
target_link_libraries(aarvis_hal_linux PUBLIC aarvis::hal)
aarvis_flight_rules(aarvis_hal_linux)
# The libcamera backend (AARVIS_WITH_LIBCAMERA, default ON if libcamera is found).
add_subdirectory(src/libcamera)

if(AARVIS_BUILD_TESTS)
  file(GLOB hal_linux_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cpp)
  aarvis_add_test(hal_linux_tests SOURCES ${hal_linux_tests} LIBS aarvis::hal_linux)

  # The in-guest check (static aarch64 in the cross build). Not a CTest test
  # by itself: tests/vm/hal_linux_vm_test.sh boots it.
  find_package(Threads REQUIRED)
  add_executable(hal_linux_vm_check test/vm_check.cpp)
  target_link_libraries(hal_linux_vm_check PRIVATE aarvis::hal_linux Threads::Threads)
  aarvis_host_rules(hal_linux_vm_check)
  # The drivers are built without RTTI (flight rules); UBSan's vptr check
  # needs the typeinfo of every polymorphic class it sees, so it is off for
  # the code that uses them.
  if(AARVIS_SANITIZE)
    target_compile_options(hal_linux_tests PRIVATE -fno-sanitize=vptr)
    target_compile_options(hal_linux_vm_check PRIVATE -fno-sanitize=vptr)
  endif()

  # The ground test's camera stimulus: plays Y8 frames into vivid's output
  # node at the camera rate (tests/vm/firmware_ground_test.sh).
  add_executable(vivid_feeder test/vivid_feeder.cpp)
  aarvis_host_rules(vivid_feeder)

  if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
    set(AARVIS_VM_CACHE "${CMAKE_BINARY_DIR}/vm-cache" CACHE PATH
        "Debian arm64 packages (kernel, busybox, can-utils) for the VM tests")
    add_test(NAME hal_linux_vm
             COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/hal_linux_vm_test.sh
                     $<TARGET_FILE:hal_linux_vm_check> ${AARVIS_VM_CACHE}
                     ${CMAKE_CURRENT_BINARY_DIR}/vm)
    set_tests_properties(hal_linux_vm PROPERTIES LABELS "vm" TIMEOUT 600)
  endif()
endif()
