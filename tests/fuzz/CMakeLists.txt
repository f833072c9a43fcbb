# libFuzzer targets, built with clang (Debian clang-14,
# libclang-rt-14-dev) with -fsanitize=fuzzer,address,undefined.
#
# This file has two roles:
#  - included from the main (gcc) build by tests/CMakeLists.txt: it only
#    registers the CTest test `fuzz_short` (label fuzz, host builds), which
#    runs run_fuzzers.sh: configure + build this folder as its own project
#    with clang++, then run every target for a fixed time on its seed corpus;
#  - configured on its own (run_fuzzers.sh does this): it builds the targets,
#    compiling the component sources they need directly (listed below).
cmake_minimum_required(VERSION 3.25)

if(NOT CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # ---- part of the main build: register the short run ----------------------
  if(NOT CMAKE_CROSSCOMPILING AND AARVIS_HOST_TOOLS)
    set(AARVIS_FUZZ_SECONDS 20 CACHE STRING "seconds per fuzz target in the fuzz_short test")
    add_test(NAME fuzz_short
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers.sh
                     ${CMAKE_BINARY_DIR}/tests/fuzz-clang ${AARVIS_FUZZ_SECONDS})
    # Every target mutates, fuzz_config too: config.cpp refuses text outside
    # a strict TOML subset before toml++ 3.3 sees it (toml_subset.hpp).
    set_tests_properties(fuzz_short PROPERTIES LABELS "fuzz" TIMEOUT 900)
  endif()
  return()
endif()

# ---- standalone: the fuzz targets -------------------------------------------
project(aarvis_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
find_path(YAML_INCLUDE_DIR yaml.h REQUIRED)
find_library(YAML_LIBRARY yaml REQUIRED)

set(FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
               -fno-sanitize-recover=undefined -fno-sanitize=vptr)
# Component sources are instrumented for coverage and sanitizers (no main).
set(LIB_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
              -fno-sanitize-recover=undefined -fno-sanitize=vptr)

function(fuzz_lib name)
  add_library(${name} STATIC ${ARGN})
  target_compile_options(${name} PRIVATE ${LIB_FLAGS})
  target_compile_definitions(${name} PUBLIC EIGEN_NO_MALLOC)
endfunction()

# Globbed as algo/imaging globs them (its SIMD kernels came as new files and
# the list here did not have them: fuzz_short failed to link).
file(GLOB fz_imaging_sources CONFIGURE_DEPENDS ${ROOT}/algo/imaging/src/*.cpp)
fuzz_lib(fz_imaging ${fz_imaging_sources})
set_source_files_properties(${ROOT}/algo/imaging/src/kernels_icia.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(fz_imaging PUBLIC ${ROOT}/algo/imaging/include)
target_link_libraries(fz_imaging PUBLIC Eigen3::Eigen)

fuzz_lib(fz_detector ${ROOT}/algo/detector/src/detector.cpp ${ROOT}/algo/detector/src/regions.cpp)
target_include_directories(fz_detector PUBLIC ${ROOT}/algo/detector/include)
target_link_libraries(fz_detector PUBLIC fz_imaging)

fuzz_lib(fz_tracker ${ROOT}/algo/tracker/src/tracker.cpp)
target_include_directories(fz_tracker PUBLIC ${ROOT}/algo/tracker/include)
target_link_libraries(fz_tracker PUBLIC fz_imaging)

fuzz_lib(fz_pose ${ROOT}/algo/pose/src/camera_model.cpp ${ROOT}/algo/pose/src/extrinsic.cpp
                 ${ROOT}/algo/pose/src/pose.cpp)
target_include_directories(fz_pose PUBLIC ${ROOT}/algo/pose/include)
target_link_libraries(fz_pose PUBLIC fz_imaging)

fuzz_lib(fz_io ${ROOT}/hal/io/src/pgm.cpp ${ROOT}/hal/io/src/template_bank.cpp
                ${ROOT}/hal/io/src/regular_file.cpp)
target_include_directories(fz_io PUBLIC ${ROOT}/hal/io/include)
target_link_libraries(fz_io PUBLIC fz_imaging)

fuzz_lib(fz_config ${ROOT}/firmware/config/src/config.cpp ${ROOT}/firmware/config/src/toml_subset.cpp)
target_include_directories(fz_config PUBLIC ${ROOT}/firmware/config/include)
target_include_directories(fz_config SYSTEM PRIVATE ${TOMLPP_INCLUDE_DIR})
target_link_libraries(fz_config PUBLIC fz_io)

fuzz_lib(fz_calibration ${ROOT}/firmware/calibration/src/calibration.cpp
                        ${ROOT}/firmware/calibration/src/sanity.cpp)
target_include_directories(fz_calibration PUBLIC ${ROOT}/firmware/calibration/include)
target_include_directories(fz_calibration SYSTEM PRIVATE ${YAML_INCLUDE_DIR})
target_link_libraries(fz_calibration PUBLIC fz_pose fz_io ${YAML_LIBRARY})

fuzz_lib(fz_icd ${ROOT}/firmware/icd/src/e2e.cpp ${ROOT}/firmware/icd/src/messages.cpp
                 ${ROOT}/firmware/icd/src/messages_v2.cpp)
target_include_directories(fz_icd PUBLIC ${ROOT}/firmware/icd/include ${ROOT}/hal/include)

# The FC's C99 receiver library, compared with aarvis::icd by fuzz_rx.
fuzz_lib(fz_rx ${ROOT}/firmware/icd/receiver/src/aarvis_rx.c)
set_target_properties(fz_rx PROPERTIES C_STANDARD 99)
target_include_directories(fz_rx PUBLIC ${ROOT}/firmware/icd/receiver/include)

fuzz_lib(fz_candump ${ROOT}/hal/sim/src/candump_can.cpp)
target_include_directories(fz_candump PUBLIC ${ROOT}/hal/sim/include ${ROOT}/hal/include)
target_link_libraries(fz_candump PUBLIC fz_io)

fuzz_lib(fz_canmon ${ROOT}/firmware/gse/canmon/src/candump.cpp)
target_include_directories(fz_canmon PUBLIC ${ROOT}/firmware/gse/canmon/src)
target_link_libraries(fz_canmon PUBLIC fz_icd)

function(fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${FUZZ_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

fuzz_target(fuzz_pgm fz_io)
fuzz_target(fuzz_config fz_config)
fuzz_target(fuzz_calibration fz_calibration)
fuzz_target(fuzz_command fz_icd)
fuzz_target(fuzz_rx fz_rx fz_icd)
fuzz_target(fuzz_candump fz_candump fz_canmon)
fuzz_target(fuzz_detector fz_detector)
fuzz_target(fuzz_tracker fz_tracker)
