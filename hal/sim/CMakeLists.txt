# hal/sim: host-only simulator code (may use the standard library freely).
#   scene/  trajectories, Dryden turbulence, receiver model, renderer, aarvis-sim
#   board/  the host-sim board's HAL parts: scenario-playing camera,
#           candump-log CAN bus, real-time and lock-step clocks
if(NOT AARVIS_HOST_TOOLS)
  return()
endif()
foreach(part scene board)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
