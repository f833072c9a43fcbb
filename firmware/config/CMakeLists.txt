# config: the board's TOML configuration, read at init with toml++ (Debian
# libtomlplusplus-dev, header-only, built here with TOML_EXCEPTIONS 0 so the
# library keeps the flight rules). toml++'s headers are exposed through a
# folder holding only a link to them, so a cross build never puts the host's
# /usr/include on its include path.
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(AARVIS_TOMLPP_DIR ${CMAKE_CURRENT_BINARY_DIR}/tomlpp-include)
file(MAKE_DIRECTORY ${AARVIS_TOMLPP_DIR})
file(CREATE_LINK ${TOMLPP_INCLUDE_DIR}/toml++ ${AARVIS_TOMLPP_DIR}/toml++ SYMBOLIC)

add_library(aarvis_config STATIC src/config.cpp src/toml_subset.cpp src/drogue_model_file.cpp)
add_library(aarvis::config ALIAS aarvis_config)
target_include_directories(aarvis_config PUBLIC include)
target_include_directories(aarvis_config SYSTEM PRIVATE ${AARVIS_TOMLPP_DIR})
target_link_libraries(aarvis_config PUBLIC aarvis::io)
aarvis_flight_rules(aarvis_config)

# The configuration -> component mapping (mapping.hpp; the firmware and
# tests/eval use it): a library of its own, so the parser above depends on
# nothing but io.
add_library(aarvis_config_mapping STATIC src/mapping.cpp)
add_library(aarvis::config_mapping ALIAS aarvis_config_mapping)
target_link_libraries(aarvis_config_mapping PUBLIC aarvis::config aarvis::pipeline aarvis::can_link
                                                    aarvis::recorder)
aarvis_flight_rules(aarvis_config_mapping)

if(AARVIS_BUILD_TESTS)
  aarvis_add_test(config_tests SOURCES test/config_test.cpp test/toml_subset_test.cpp test/drogue_model_file_test.cpp
                  LIBS aarvis::config)
  target_include_directories(config_tests PRIVATE src)
  # toml++ calls operator new: the allocation guard's --wrap symbols must come
  # after this library on the link line, so name the guard again.
  target_compile_definitions(config_tests PRIVATE
    AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}"
    AARVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  aarvis_add_test(config_mapping_tests SOURCES test/mapping_test.cpp LIBS aarvis::config_mapping)
endif()
