# Debian packages from the install() rules, with CPack's DEB generator
# (docs/building.md, "Packages"). Each package is one install component:
#   target     aarvis            the board's firmware, CAN monitor, config
#                                (conffile), asset folder, systemd unit
#                                (bsp/arm64-mc/package/)
#   libcamera  aarvis-libcamera  aarvis-fw-libcamera and its unit, when built
#   ground     aarvis-ground     the ground tools (host builds only)
# A board or tool folder declares its package with aarvis_deb_package() and
# installs into its component; the top-level CMakeLists calls
# aarvis_packaging_finalize() last, which hands every declared package to
# CPack. `cpack` in a build folder then writes <name>_<version>_<arch>.deb
# for each (arm64 in the aarch64 build, the host's architecture elsewhere).
# Release packages come from the aarch64 and host-release builds; the host
# (ASan) build packages only for its test.

# Where the packages put things (one place: the unit, the installed config
# and the docs are generated from these).
set(AARVIS_ETC_DIR /etc/aarvis)
set(AARVIS_ASSET_DIR /var/lib/aarvis)
set(AARVIS_UNIT_DIR /lib/systemd/system)
set(AARVIS_PACKAGE_MAINTAINER "aarvis maintainers <aarvis-maintainers@example.org>"
    CACHE STRING "Maintainer field of the aarvis Debian packages")

# The architecture the packages are for: Debian's name for the target.
if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  set(AARVIS_DEB_ARCH arm64)
else()
  find_program(AARVIS_DPKG dpkg)
  if(AARVIS_DPKG)
    execute_process(COMMAND ${AARVIS_DPKG} --print-architecture OUTPUT_VARIABLE AARVIS_DEB_ARCH
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
  else()
    set(AARVIS_DEB_ARCH amd64)
  endif()
endif()

set(AARVIS_DEB_TEMPLATES ${CMAKE_CURRENT_LIST_DIR}/deb)

# aarvis_deb_package(<component> NAME <package> SUMMARY <one line>
#                    DESCRIPTION <paragraph> [DEPENDS ...] [RECOMMENDS ...]
#                    [SUGGESTS ...] [CONFLICTS ...] [SHLIBDEPS]
#                    [CONTROL_EXTRA <files>] [LINTIAN_OVERRIDES <file>])
# declares a package and installs its Debian documentation (copyright, the
# compressed changelog) and lintian overrides into the component.
# SHLIBDEPS: Depends from dpkg-shlibdeps (dynamically linked host programs).
function(_aarvis_deb_var name value)
  set_property(GLOBAL APPEND PROPERTY AARVIS_DEB_VAR_NAMES ${name})
  set_property(GLOBAL PROPERTY AARVIS_DEB_VAR_${name} "${value}")
endfunction()

function(aarvis_deb_package component)
  cmake_parse_arguments(P "SHLIBDEPS" "NAME;SUMMARY;DESCRIPTION;LINTIAN_OVERRIDES"
                        "DEPENDS;RECOMMENDS;SUGGESTS;CONFLICTS;CONTROL_EXTRA" ${ARGN})
  if(NOT P_NAME OR NOT P_SUMMARY OR NOT P_DESCRIPTION)
    message(FATAL_ERROR "aarvis_deb_package(${component}): NAME, SUMMARY and DESCRIPTION are required")
  endif()
  string(TOUPPER ${component} C)
  set_property(GLOBAL APPEND PROPERTY AARVIS_DEB_COMPONENTS ${component})
  # One global property per CPack variable (values may hold lists).
  set(summary_and_text "${P_SUMMARY}\n${P_DESCRIPTION}")
  _aarvis_deb_var(CPACK_DEBIAN_${C}_PACKAGE_NAME "${P_NAME}")
  _aarvis_deb_var(CPACK_DEBIAN_${C}_DESCRIPTION "${summary_and_text}")
  _aarvis_deb_var(CPACK_COMPONENT_${C}_DESCRIPTION "${summary_and_text}")
  foreach(field DEPENDS RECOMMENDS SUGGESTS CONFLICTS)
    if(P_${field})
      list(JOIN P_${field} ", " value)
      _aarvis_deb_var(CPACK_DEBIAN_${C}_PACKAGE_${field} "${value}")
    endif()
  endforeach()
  if(P_SHLIBDEPS)
    _aarvis_deb_var(CPACK_DEBIAN_${C}_PACKAGE_SHLIBDEPS ON)
  endif()
  if(P_CONTROL_EXTRA)
    _aarvis_deb_var(CPACK_DEBIAN_${C}_PACKAGE_CONTROL_EXTRA "${P_CONTROL_EXTRA}")
  endif()

  # /usr/share/doc/<package>: copyright and a native changelog, gzip -9n
  # (best compression, no name or time stamp in the header: lintian checks
  # both). The changelog's date honours SOURCE_DATE_EPOCH.
  set(doc ${CMAKE_BINARY_DIR}/deb-doc/${P_NAME})
  set(AARVIS_DEB_PACKAGE ${P_NAME})
  string(TIMESTAMP AARVIS_DEB_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
  configure_file(${AARVIS_DEB_TEMPLATES}/copyright.in ${doc}/copyright @ONLY)
  configure_file(${AARVIS_DEB_TEMPLATES}/changelog.in ${doc}/changelog @ONLY)
  execute_process(COMMAND gzip -9nf ${doc}/changelog RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "aarvis_deb_package(${component}): gzip -9n ${doc}/changelog failed")
  endif()
  install(FILES ${doc}/copyright ${doc}/changelog.gz DESTINATION share/doc/${P_NAME}
          COMPONENT ${component})
  if(P_LINTIAN_OVERRIDES)
    install(FILES ${P_LINTIAN_OVERRIDES} DESTINATION share/lintian/overrides RENAME ${P_NAME}
            COMPONENT ${component})
  endif()
endfunction()

# aarvis_man_page(<program> COMPONENTS <c>... SUMMARY <line> DESCRIPTION <text>
#                 DOCS <docs pages> [FILES <roff text>] [SEE_ALSO <text>])
# writes a short manual page (section 1) for an installed program: what it
# is, where its options and full description are, and installs it gzip -9n
# into share/man/man1 of each component. Plain text only: no line may start
# with '.' or '\''.
function(aarvis_man_page program)
  cmake_parse_arguments(M "" "SUMMARY;DESCRIPTION;DOCS;FILES;SEE_ALSO" "COMPONENTS" ${ARGN})
  set(MAN_NAME ${program})
  set(MAN_SUMMARY "${M_SUMMARY}")
  set(MAN_DESCRIPTION "${M_DESCRIPTION}")
  set(MAN_DOCS "${M_DOCS}")
  if(M_FILES)
    set(MAN_FILES ".SH FILES\n${M_FILES}")
  else()
    set(MAN_FILES "")
  endif()
  if(M_SEE_ALSO)
    set(MAN_SEE_ALSO "${M_SEE_ALSO}")
  else()
    set(MAN_SEE_ALSO "aarvis-canmon(1)")
  endif()
  string(TIMESTAMP MAN_DATE "%Y-%m-%d" UTC)
  set(dir ${CMAKE_BINARY_DIR}/deb-man)
  configure_file(${AARVIS_DEB_TEMPLATES}/manpage.1.in ${dir}/${program}.1 @ONLY)
  execute_process(COMMAND gzip -9nf ${dir}/${program}.1 RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "aarvis_man_page(${program}): gzip -9n failed")
  endif()
  foreach(c IN LISTS M_COMPONENTS)
    install(FILES ${dir}/${program}.1.gz DESTINATION share/man/man1 COMPONENT ${c})
  endforeach()
endfunction()

# aarvis_installed_config(<in> <out>): the board config as the package
# installs it: every [paths] file (calibration, probe_mask, templates, and
# drogue_model unless "templates") moved to AARVIS_ASSET_DIR, its file name
# kept, and [recorder] dir set to AARVIS_ASSET_DIR/recordings. The source file keeps its own paths (the tests read them); a key
# that is missing stops the configure, so the installed file can never keep
# a build-machine path.
function(aarvis_installed_config in out)
  file(READ ${in} text)
  foreach(key calibration probe_mask templates drogue_model)
    if(NOT text MATCHES "\n${key} = \"([^\"]*)\"")
      message(FATAL_ERROR "${in}: no '${key} = \"...\"' line in [paths]: cannot point it at "
                          "${AARVIS_ASSET_DIR}")
    endif()
    set(value "${CMAKE_MATCH_1}")
    if(key STREQUAL "drogue_model" AND value STREQUAL "templates")
      continue()
    endif()
    get_filename_component(name "${value}" NAME)
    string(REPLACE "\n${key} = \"${value}\"" "\n${key} = \"${AARVIS_ASSET_DIR}/${name}\"" text
           "${text}")
  endforeach()
  # [recorder] dir: the box's recordings live next to its assets (the
  # recorder creates the folder; docs/target.md).
  if(NOT text MATCHES "\n\\[recorder\\][^\n]*\n(([^[][^\n]*)?\n)*dir = \"([^\"]*)\"")
    message(FATAL_ERROR "${in}: no 'dir = \"...\"' line in [recorder]: cannot point it at "
                        "${AARVIS_ASSET_DIR}/recordings")
  endif()
  string(REPLACE "\ndir = \"${CMAKE_MATCH_3}\"" "\ndir = \"${AARVIS_ASSET_DIR}/recordings\"" text
         "${text}")
  file(WRITE ${out}
       "# Installed by the aarvis package as a conffile: your edits are kept on\n"
       "# upgrade. [paths] point at ${AARVIS_ASSET_DIR}, the box's assets, and\n"
       "# [recorder] dir at ${AARVIS_ASSET_DIR}/recordings (docs/target.md).\n"
       "${text}")
endfunction()

# aarvis_config_int(<file> <key> <var>): an integer key of a TOML file
# (`key = 12`), for the unit's settings that must agree with the config.
function(aarvis_config_int file key var)
  file(READ ${file} text)
  if(NOT text MATCHES "\n${key} = (-?[0-9]+)")
    message(FATAL_ERROR "${file}: no integer '${key} = N' line")
  endif()
  set(${var} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

# Hands the declared packages to CPack (call once, after every add_subdirectory).
macro(aarvis_packaging_finalize)
  get_property(_aarvis_components GLOBAL PROPERTY AARVIS_DEB_COMPONENTS)
  get_property(_aarvis_names GLOBAL PROPERTY AARVIS_DEB_VAR_NAMES)
  foreach(_n IN LISTS _aarvis_names)
    get_property(${_n} GLOBAL PROPERTY AARVIS_DEB_VAR_${_n})
  endforeach()
  set(CPACK_GENERATOR DEB)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL ${_aarvis_components})
  set(CPACK_PACKAGE_NAME aarvis)
  set(CPACK_PACKAGE_VENDOR "aarvis")
  set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
  set(CPACK_PACKAGE_CONTACT "${AARVIS_PACKAGE_MAINTAINER}")
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_STRIP_FILES ON)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${AARVIS_DEB_ARCH})
  set(CPACK_DEBIAN_PACKAGE_SECTION misc)
  set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
  set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
  if(AARVIS_SANITIZE)
    # The ASan build packages only for its test: xz on its ~250 MB of
    # sanitizer binaries takes minutes on two cores, gzip seconds.
    set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
  else()
    set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
  endif()
  set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/packages)
  set(CPACK_OUTPUT_CONFIG_FILE ${CMAKE_BINARY_DIR}/CPackConfig.cmake)
  include(CPack)
  if(AARVIS_BUILD_TESTS)
    # cpack + dpkg-deb + lintian on this build's packages (no qemu: the
    # arm64 packages are only inspected). Needs the whole build first.
    add_test(NAME package_deb
             COMMAND ${PROJECT_SOURCE_DIR}/cmake/deb/package_test.sh ${CMAKE_BINARY_DIR}
                     ${AARVIS_DEB_ARCH} ${CMAKE_BINARY_DIR}/package-test)
    # The aarch64 test preset runs label "unit" only: the package test is
    # one of its stage's tests there.
    if(CMAKE_CROSSCOMPILING)
      set_tests_properties(package_deb PROPERTIES LABELS "package;unit" TIMEOUT 600)
    else()
      set_tests_properties(package_deb PROPERTIES LABELS "package" TIMEOUT 600)
    endif()
  endif()
endmacro()
