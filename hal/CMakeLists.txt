# hal: the hardware abstraction layer. Nothing here uses the firmware.
#   include/  pure interfaces (camera, CAN bus, clock, health); no OS header,
#             no allocation
#   io/       the small util layer under the boards and tools: error text,
#             PGM files, the template bank (uses algo's image types only)
#   linux/    the Linux drivers: V4L2, libcamera, SocketCAN, POSIX clock,
#             real-time set-up
#   sim/      the host-sim board's parts: scenario-playing camera,
#             candump-log CAN bus, lock-step clock (host only)
add_library(aarvis_hal INTERFACE)
add_library(aarvis::hal ALIAS aarvis_hal)
target_include_directories(aarvis_hal INTERFACE include)

add_subdirectory(io)
add_subdirectory(linux)
if(AARVIS_HOST_TOOLS)
  add_subdirectory(sim)
endif()
