# aarvis-fw-libcamera: the flight application with the libcamera camera
# backend (board.camera_backend = "libcamera" on arm64-mc, docs/target.md).
# Its own folder because it must be linked dynamically on aarch64 (libcamera
# is a shared library) and dropping the toolchain's -static from
# CMAKE_EXE_LINKER_FLAGS is directory-scoped: aarvis-fw stays static.
if(AARVIS_STATIC_EXECUTABLES)
  string(REPLACE "-static" "" CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS}")
endif()

add_executable(aarvis-fw-libcamera main.cpp)
target_link_libraries(aarvis-fw-libcamera PRIVATE aarvis_bsp_arm64_mc aarvis::hal_libcamera)
aarvis_flight_rules(aarvis-fw-libcamera)
if(CMAKE_CROSSCOMPILING)
  # No RUNPATH into the build's libcamera sysroot: on the board the
  # libraries are Debian's, in the standard paths (package aarvis-libcamera),
  # and in the VM test they are copied into the guest's. Without this the
  # package's install step has to rewrite a RUNPATH and cannot.
  set_target_properties(aarvis-fw-libcamera PROPERTIES SKIP_BUILD_RPATH ON)
endif()

if(AARVIS_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  # Host (no SocketCAN, no camera): the variant gets past the board's "no
  # libcamera support" refusal; aarvis-fw, same config, does not (variant_test.sh).
  add_test(NAME firmware_libcamera_variant
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/variant_test.sh $<TARGET_FILE:aarvis-fw-libcamera>
                   $<TARGET_FILE:aarvis-fw-arm64-mc> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/variant)
  set_tests_properties(firmware_libcamera_variant PROPERTIES LABELS unit TIMEOUT 60)
endif()

if(AARVIS_BUILD_TESTS AND CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  # The variant in the emulated ARM computer against vimc ("Sensor B",
  # BGR888 636x480), CAN on vcan0 (vm_test.sh; the cache is libcamera_vm's).
  add_test(NAME firmware_libcamera_vm
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm_test.sh $<TARGET_FILE:aarvis-fw-libcamera>
                   ${AARVIS_LIBCAMERA_SYSROOT} ${CMAKE_BINARY_DIR}/vm-cache ${CMAKE_CURRENT_BINARY_DIR}/vm)
  set_tests_properties(firmware_libcamera_vm PROPERTIES LABELS "vm" TIMEOUT 600)
endif()
