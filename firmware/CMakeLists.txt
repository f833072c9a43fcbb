# firmware: the flight application (60 Hz executive, detect/track pipeline,
# CAN ICD) and the ground-support programs (gse/).
foreach(part io icd calibration config executive pipeline gse)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# aarvis-fw: the application (firmware/app): options, init, the 60 Hz loop of
# the executive, the CAN link (ICD), the summary. The app library is what the
# end-to-end tests drive; the host-sim board is linked where it is built.
add_library(aarvis_fw_app STATIC app/src/firmware.cpp app/src/can_link.cpp
                               app/src/board_arm64_mc.cpp)
target_include_directories(aarvis_fw_app PUBLIC app/src)
target_link_libraries(aarvis_fw_app PUBLIC aarvis::executive aarvis::config aarvis::config_mapping
                                            aarvis::icd aarvis::io
                                            aarvis::calibration aarvis::pipeline aarvis::algo
                                            aarvis::hal aarvis::hal_linux)
target_compile_definitions(aarvis_fw_app PRIVATE AARVIS_VERSION="${PROJECT_VERSION}"
                                                 AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET aarvis::sim_board)
  target_link_libraries(aarvis_fw_app PUBLIC aarvis::sim_board)
  target_compile_definitions(aarvis_fw_app PUBLIC AARVIS_HAVE_SIM_BOARD)
endif()
aarvis_flight_rules(aarvis_fw_app)

# The ground test in the emulated ARM computer (tests/vm) runs aarvis-canmon
# live on vcan0 next to the firmware: the cross build (no other host tools)
# builds it too.
if(NOT AARVIS_HOST_TOOLS AND CMAKE_CROSSCOMPILING)
  add_subdirectory(gse/canmon)
endif()

add_executable(aarvis-fw app/main.cpp)
target_link_libraries(aarvis-fw PRIVATE aarvis_fw_app)
aarvis_flight_rules(aarvis-fw)
# aarvis-fw-libcamera (dynamic on aarch64: its own folder, app/libcamera).
if(TARGET aarvis::hal_libcamera)
  add_subdirectory(app/libcamera)
endif()

if(AARVIS_BUILD_TESTS AND TARGET aarvis::sim_board)
  aarvis_add_test(firmware_e2e_tests SOURCES app/test/firmware_e2e_test.cpp
                  LIBS aarvis_fw_app aarvis::sim_board aarvis::sim_scene)
  target_compile_definitions(firmware_e2e_tests PRIVATE
    AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}" AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
include(app/test/scenario_tests.cmake)  # whole-scenario firmware tests (label scenario)
