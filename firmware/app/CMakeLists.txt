# app: aarvis-fw on any board (bsp/<board>/ implements app::BoardPort and
# has the main()): options, init, the 60 Hz loop of the executive, the
# summary. The board executables and the end-to-end tests link this library.
add_library(aarvis_fw_app STATIC src/options.cpp src/firmware.cpp)
add_library(aarvis::app ALIAS aarvis_fw_app)
target_include_directories(aarvis_fw_app PUBLIC include)
target_link_libraries(aarvis_fw_app PUBLIC aarvis::topology aarvis::config aarvis::calibration
                                            aarvis::io aarvis::executive aarvis::pipeline
                                            aarvis::hal)
target_link_libraries(aarvis_fw_app PRIVATE aarvis::version)
target_compile_definitions(aarvis_fw_app PRIVATE AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
aarvis_flight_rules(aarvis_fw_app)
