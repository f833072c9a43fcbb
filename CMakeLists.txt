cmake_minimum_required(VERSION 3.25)
project(aarvis VERSION 0.1.0 LANGUAGES C CXX)

# aarvis: monocular drogue tracker for probe-and-drogue aerial refuelling.
# Parts: algo (pure vision, flight path), hal (interfaces + boards' drivers),
# firmware (the 60 Hz executive and ground tools), bsp (boards), tests.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AARVIS_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AARVIS_LINT "Register clang-tidy/cppcheck checks as tests" OFF)
option(AARVIS_BUILD_TESTS "Build CppUTest suites" ON)
option(AARVIS_HOST_TOOLS "Build host-only programs (simulator, ground tools)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AarvisRules)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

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
add_subdirectory(bsp)
if(AARVIS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
