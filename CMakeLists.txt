cmake_minimum_required(VERSION 3.25)
project(aarvis VERSION 0.1.0 LANGUAGES C CXX)

# aarvis: monocular drogue tracker for probe-and-drogue aerial refuelling.
# Layers, lowest first; each uses only itself and the layers below it
# (tests/lint/layering.py checks includes and links):
#   algo      pure vision and geometry (flight path)
#   hal       interfaces, the io util layer, Linux drivers, the sim board's parts
#   firmware  the flight application's components, and the ground tools (gse/)
#   bsp       one folder per board: board code, config, the board's aarvis-fw
#   tests/sim the simulated world (scene renderer, aarvis-sim, fault decorators)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AARVIS_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AARVIS_LINT "Register clang-tidy/cppcheck checks as tests" OFF)
option(AARVIS_BUILD_TESTS "Build CppUTest suites" ON)
option(AARVIS_HOST_TOOLS "Build host-only programs (simulator, ground tools)" ON)

# cpack (and the install target) install what is built and build nothing
# themselves: "preinstall" would otherwise build every target of the tree,
# and the package test runs beside the other tests after the build. Build
# first, then cpack (docs/building.md, "Packages").
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AarvisRules)
include(AarvisPackaging)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# One result on every machine: the same frames give the same CAN frames bit
# for bit on the host build and on the aarch64 target (the VM ground test
# plays the guest's flight recording on the host and compares). So no fused
# multiply-add anywhere: GCC fuses a*b+c by default where the machine has
# FMA (every aarch64; x86-64 only with -mfma), and Eigen's NEON packets call
# vfma whenever __ARM_FEATURE_FMA is defined. The SIMD kernels equal their
# scalar references bit for bit (algo/imaging), so SSE2 and NEON agree.
add_compile_options(-ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  add_compile_options(-U__ARM_FEATURE_FMA)
endif()

if(AARVIS_SANITIZE)
  # vptr checking needs RTTI, which the flight targets do not have.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(AARVIS_BUILD_TESTS)
  enable_testing()
  include(AarvisCppUTest)
endif()

add_subdirectory(algo)
add_subdirectory(hal)
add_subdirectory(firmware)
if(AARVIS_HOST_TOOLS)
  add_subdirectory(tests/sim)
endif()
add_subdirectory(bsp)
if(AARVIS_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Debian packages (cmake/AarvisPackaging.cmake): the board's (aarvis,
# aarvis-libcamera: bsp/arm64-mc/package/) and, in host builds, the ground
# tools'. `cpack` in the build folder writes them to packages/.
if(AARVIS_HOST_TOOLS)
  aarvis_deb_package(ground NAME aarvis-ground SHLIBDEPS
    SUMMARY "ground tools of the aarvis drogue-tracking sensor"
    DESCRIPTION "aarvis-replay (the flight pipeline on recorded or simulated frames),\naarvis-calib (camera calibration), aarvis-template (template banks and the\ndrogue model), aarvis-sim (scenario renderer) and aarvis-canmon (CAN\nmonitor and decoder), for the ground station."
    CONFLICTS aarvis)
endif()
aarvis_packaging_finalize()
