# firmware: the flight application, one folder per component (each with its
# headers, sources, tests and design note), in dependency order:
#   icd          CAN frames and E2E protection (the ICD)
#   calibration  camera calibration files
#   config       the board configuration (TOML)
#   integrity    reason codes and protection levels
#   executive    the 60 Hz rate group and the position filter
#   pipeline     detector -> tracker -> pose: one cycle's work
#   recorder     the flight recorder: per-cycle frames and records, on disk
#   can_link     the executive's Link on a hal::CanBus
#   topology     wiring only: owns and connects pipeline, CAN link, executive
#   app          aarvis-fw's options, init, loop and summary on any board
# (version/ writes the version once, for all of them), and the
# ground-support programs (gse/, host only). The boards and their
# executables are in bsp/.
foreach(part version icd calibration config integrity executive pipeline recorder can_link topology app gse)
  add_subdirectory(${part})
endforeach()

# The ground test in the emulated ARM computer (tests/vm) runs aarvis-canmon
# live on vcan0 next to the firmware: the cross build (no other host tools)
# builds it too.
if(NOT AARVIS_HOST_TOOLS AND CMAKE_CROSSCOMPILING)
  add_subdirectory(gse/canmon)
endif()
