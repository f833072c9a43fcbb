# tests/sim: the simulated world, above the firmware (like ArduPilot's
# libraries/SITL beside AP_HAL_SITL). Host only.
#   scene/   trajectories, Dryden turbulence, receiver + LQR, the renderer,
#            the scenario writer; aarvis-sim
#   truth/   the one truth.csv reader (sim::TruthTable)
#   faults/  the fault decorators the host-sim board wraps around its camera,
#            its CAN bus and the pipeline's work (docs/faults.md)
add_subdirectory(truth)
add_subdirectory(scene)
add_subdirectory(faults)
