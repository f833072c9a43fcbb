# The libcamera camera backend (aarvis_hal_libcamera) and the programs that
# exercise it. AARVIS_WITH_LIBCAMERA defaults to ON where libcamera is found:
#  - host: Debian's libcamera-dev (pkg-config libcamera);
#  - aarch64 cross build: Debian's arm64 libcamera packages, unpacked with
#    dpkg -x by tests/vm/libcamera_sysroot.sh into <build>/libcamera-sysroot
#    at the first configure (never libcamera-dev:arm64 through multiarch).
# The aarch64 programs here are linked dynamically (libcamera is a shared
# library): this folder drops the toolchain's -static. They run in the
# qemu-system VM (tests/vm/libcamera_vm_test.sh), not under qemu-user.
set(_aarvis_lc_found OFF)
set(_aarvis_lc_why "")
if(CMAKE_CROSSCOMPILING)
  set(AARVIS_LIBCAMERA_SYSROOT "${CMAKE_BINARY_DIR}/libcamera-sysroot" CACHE PATH
      "Debian's arm64 libcamera packages unpacked with dpkg -x (tests/vm/libcamera_sysroot.sh)")
  if(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64"
     AND NOT (DEFINED AARVIS_WITH_LIBCAMERA AND NOT AARVIS_WITH_LIBCAMERA))
    if(NOT EXISTS "${AARVIS_LIBCAMERA_SYSROOT}/.complete")
      message(STATUS "libcamera: fetching Debian's arm64 libcamera packages into ${AARVIS_LIBCAMERA_SYSROOT}")
      execute_process(
        COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/libcamera_sysroot.sh ${AARVIS_LIBCAMERA_SYSROOT}
        RESULT_VARIABLE _lc_rc OUTPUT_QUIET ERROR_VARIABLE _lc_err)
      if(_lc_rc EQUAL 0)
        file(TOUCH "${AARVIS_LIBCAMERA_SYSROOT}/.complete")
      else()
        string(REGEX MATCHALL "[^\n]*ERROR[^\n]*" _lc_errline "${_lc_err}")
        set(_aarvis_lc_why "tests/vm/libcamera_sysroot.sh failed: ${_lc_errline}")
      endif()
    endif()
    set(_lc_lib "${AARVIS_LIBCAMERA_SYSROOT}/usr/lib/aarch64-linux-gnu")
    if(EXISTS "${AARVIS_LIBCAMERA_SYSROOT}/.complete" AND EXISTS "${_lc_lib}/libcamera.so")
      add_library(aarvis_libcamera_arm64 INTERFACE IMPORTED)
      target_include_directories(aarvis_libcamera_arm64 INTERFACE
                                 "${AARVIS_LIBCAMERA_SYSROOT}/usr/include/libcamera")
      target_link_libraries(aarvis_libcamera_arm64 INTERFACE
                            "${_lc_lib}/libcamera.so" "${_lc_lib}/libcamera-base.so")
      # libcamera's own dependencies (libdw, lttng-ust, gnutls...) are only
      # resolved at link time, from the sysroot.
      target_link_options(aarvis_libcamera_arm64 INTERFACE
        "LINKER:-rpath-link,${_lc_lib}:${AARVIS_LIBCAMERA_SYSROOT}/lib/aarch64-linux-gnu")
      add_library(aarvis::libcamera ALIAS aarvis_libcamera_arm64)
      set(_aarvis_lc_found ON)
    endif()
  endif()
else()
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(LIBCAMERA QUIET IMPORTED_TARGET libcamera)
  endif()
  if(LIBCAMERA_FOUND)
    add_library(aarvis::libcamera ALIAS PkgConfig::LIBCAMERA)
    set(_aarvis_lc_found ON)
  else()
    set(_aarvis_lc_why "pkg-config finds no libcamera: install libcamera-dev (toolchains/bootstrap-debian12.sh)")
  endif()
endif()

option(AARVIS_WITH_LIBCAMERA "Build the libcamera camera backend (default: ON if libcamera is found)"
       ${_aarvis_lc_found})
if(NOT AARVIS_WITH_LIBCAMERA)
  if(_aarvis_lc_why)
    message(STATUS "libcamera backend: off (${_aarvis_lc_why})")
  endif()
  return()
endif()
if(NOT _aarvis_lc_found)
  message(FATAL_ERROR "AARVIS_WITH_LIBCAMERA=ON but libcamera was not found: ${_aarvis_lc_why}")
endif()
message(STATUS "libcamera backend: on")

add_library(aarvis_hal_libcamera STATIC libcamera_camera.cpp)
add_library(aarvis::hal_libcamera ALIAS aarvis_hal_libcamera)
target_link_libraries(aarvis_hal_libcamera PUBLIC aarvis::hal_linux PRIVATE aarvis::libcamera)
find_package(Threads REQUIRED)
target_link_libraries(aarvis_hal_libcamera PUBLIC Threads::Threads)
aarvis_flight_rules(aarvis_hal_libcamera)
set_property(GLOBAL PROPERTY AARVIS_HAVE_LIBCAMERA ON)

if(NOT AARVIS_BUILD_TESTS)
  return()
endif()
if(AARVIS_STATIC_EXECUTABLES)
  string(REPLACE "-static" "" CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS}")
endif()
set(_lc_test ${CMAKE_CURRENT_SOURCE_DIR}/../../test/libcamera)

# The in-guest check: LibcameraCamera through hal::Camera in a 60 Hz loop,
# with the allocation guard (interposed malloc, per thread) around the loop.
add_executable(libcamera_vm_check ${_lc_test}/libcamera_vm_check.cpp
                                  ${PROJECT_SOURCE_DIR}/tests/support/alloc_guard.cpp)
target_include_directories(libcamera_vm_check PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(libcamera_vm_check PRIVATE aarvis::hal_libcamera aarvis::libcamera
                                                 ${CMAKE_DL_LIBS})
target_compile_options(libcamera_vm_check PRIVATE -fno-builtin)
# As in tests/CMakeLists.txt: operator new is wrapped at link time; the
# malloc family is interposed (dynamic program: dlsym(RTLD_NEXT)); the guard
# itself is not instrumented.
foreach(sym _Znwm _Znam _ZnwmRKSt9nothrow_t _ZnamRKSt9nothrow_t _ZnwmSt11align_val_t
            _ZnamSt11align_val_t)
  target_link_options(libcamera_vm_check PRIVATE "LINKER:--wrap=${sym}")
endforeach()
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/support/alloc_guard.cpp PROPERTIES
                            COMPILE_OPTIONS "-fno-sanitize=all")
aarvis_host_rules(libcamera_vm_check)
if(AARVIS_SANITIZE)
  target_compile_options(libcamera_vm_check PRIVATE -fno-sanitize=vptr)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  # Host: the backend against the real libcamera on a machine without
  # cameras (clean failures, no crash, no leak of requests).
  aarvis_add_test(libcamera_camera_tests SOURCES ${_lc_test}/libcamera_camera_test.cpp
                  LIBS aarvis::hal_libcamera aarvis::libcamera)
  if(AARVIS_SANITIZE)
    target_compile_options(libcamera_camera_tests PRIVATE -fno-sanitize=vptr)
    set_tests_properties(libcamera_camera_tests PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${_lc_test}/libcamera_lsan.supp;LIBCAMERA_LOG_LEVELS=*:ERROR")
  else()
    set_tests_properties(libcamera_camera_tests PROPERTIES ENVIRONMENT "LIBCAMERA_LOG_LEVELS=*:ERROR")
  endif()
elseif(CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  add_test(NAME libcamera_vm
           COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/libcamera_vm_test.sh
                   $<TARGET_FILE:libcamera_vm_check> ${AARVIS_LIBCAMERA_SYSROOT}
                   ${CMAKE_BINARY_DIR}/vm-cache ${CMAKE_CURRENT_BINARY_DIR}/vm)
  set_tests_properties(libcamera_vm PROPERTIES LABELS "vm" TIMEOUT 600)
endif()
