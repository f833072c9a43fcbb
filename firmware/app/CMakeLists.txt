# app: aarvis-fw on any board (bsp/<board>/ implements app::BoardPort and
# has the main()): options, init, the 60 Hz loop of the executive, the
# summary. The board executables and the end-to-end tests link this library.
add_library(aarvis_fw_app STATIC src/options.cpp src/firmware.cpp)
add_library(aarvis::app ALIAS aarvis_fw_app)
target_include_directories(aarvis_fw_app PUBLIC include)
target_link_libraries(aarvis_fw_app PUBLIC aarvis::topology aarvis::config aarvis::calibration
                                            aarvis::io aarvis::executive aarvis::pipeline
                                            aarvis::hal aarvis::recorder aarvis::config_mapping)
target_link_libraries(aarvis_fw_app PRIVATE aarvis::version)
# The build id a recording names (firmware/recorder): the version and the git
# commit at configure time ("+dirty" with uncommitted changes); reconfigure to
# refresh it.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE aarvis_commit OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE aarvis_git_rc ERROR_QUIET)
if(NOT aarvis_git_rc EQUAL 0 OR aarvis_commit STREQUAL "")
  set(aarvis_commit "unknown")
else()
  execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} diff --quiet HEAD
                  RESULT_VARIABLE aarvis_dirty ERROR_QUIET)
  if(NOT aarvis_dirty EQUAL 0)
    string(APPEND aarvis_commit "+dirty")
  endif()
endif()
target_compile_definitions(aarvis_fw_app PRIVATE AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           AARVIS_BUILD_COMMIT="${aarvis_commit}"
                           AARVIS_VERSION_TEXT="${PROJECT_VERSION}")
aarvis_flight_rules(aarvis_fw_app)
