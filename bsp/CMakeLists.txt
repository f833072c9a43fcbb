# bsp: one folder per board, each with its board code (an app::BoardPort),
# its config.toml and its executable, aarvis-fw, in build/<preset>/bsp/<board>/.
# The build preset chooses the boards: the simulator board needs the host
# tools (tests/sim), so the aarch64 preset builds arm64-mc only.
add_subdirectory(arm64-mc)
if(AARVIS_HOST_TOOLS)
  add_subdirectory(host-sim)
endif()
