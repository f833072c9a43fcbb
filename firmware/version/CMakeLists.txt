# version: the one place the firmware's version is written (from project()).
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/aarvis/version/version.hpp @ONLY)
add_library(aarvis_version INTERFACE)
add_library(aarvis::version ALIAS aarvis_version)
target_include_directories(aarvis_version INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/include)
