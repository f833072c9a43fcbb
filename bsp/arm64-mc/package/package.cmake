# The arm64-mc board's Debian packages (cmake/AarvisPackaging.cmake):
#   aarvis            aarvis-fw, aarvis-canmon (firmware/gse/canmon installs
#                     itself into this component too), the board config as the
#                     conffile /etc/aarvis/config.toml, the asset folder
#                     /var/lib/aarvis, aarvis.service
#   aarvis-libcamera  aarvis-fw-libcamera and aarvis-libcamera.service, when
#                     the libcamera variant is built (it is dynamically linked
#                     against Debian's libcamera: a separate package keeps
#                     those libraries off boxes with a V4L2 camera)
# The aarch64 build makes them for arm64; a host build makes the same
# packages for its own architecture (the package test, label package).
set(pkg ${CMAKE_CURRENT_LIST_DIR})
set(gen ${CMAKE_CURRENT_BINARY_DIR}/package)

# The config as installed: [paths] in the asset folder.
aarvis_installed_config(${CMAKE_CURRENT_SOURCE_DIR}/config.toml ${gen}/config.toml)
install(FILES ${gen}/config.toml DESTINATION ${AARVIS_ETC_DIR} COMPONENT target)
# The asset folder: the box's calibration, mask, templates and drogue model
# go here (docs/target.md); the package ships the folder only.
install(DIRECTORY DESTINATION ${AARVIS_ASSET_DIR} COMPONENT target)
install(TARGETS aarvis-fw-arm64-mc RUNTIME DESTINATION bin COMPONENT target)
set(fw_files ".TP\n.I ${AARVIS_ETC_DIR}/config.toml\nthe board configuration (a conffile)\n.TP\n.I ${AARVIS_ASSET_DIR}\nthe calibration, probe mask, template bank and drogue model\n.TP\n.I ${AARVIS_UNIT_DIR}\nthe units aarvis.service and aarvis-libcamera.service")
aarvis_man_page(aarvis-fw COMPONENTS target
  SUMMARY "aarvis flight firmware on the arm64-mc mission computer"
  DESCRIPTION "aarvis-fw runs the 60 Hz drogue-tracking loop on the V4L2 camera and the\nSocketCAN bus named in its configuration and sends the drogue position on\nCAN. Started by systemd (aarvis.service) it reports READY=1 once init has\nsucceeded, kicks the watchdog once per completed cycle and sets the\nservice status line once a second."
  DOCS "docs/target.md, also /usr/share/doc/aarvis/target.md; docs/firmware.md"
  FILES "${fw_files}"
  SEE_ALSO "aarvis-canmon(1), systemctl(1), journalctl(1)")
# The unit's Documentation=: install, service, CAN and camera set-up.
install(FILES ${PROJECT_SOURCE_DIR}/docs/target.md DESTINATION share/doc/aarvis COMPONENT target)

# The unit's real-time limits follow the config's [board] keys.
aarvis_config_int(${CMAKE_CURRENT_SOURCE_DIR}/config.toml rt_cpu AARVIS_RT_CPU)
aarvis_config_int(${CMAKE_CURRENT_SOURCE_DIR}/config.toml rt_fifo_priority AARVIS_UNIT_RTPRIO)
if(AARVIS_UNIT_RTPRIO LESS 1)
  set(AARVIS_UNIT_RTPRIO 0)
endif()

# aarvis_arm64_unit(<package> <component> <unit> <executable> <conflicts> <affinity line>)
function(aarvis_arm64_unit AARVIS_UNIT_PACKAGE component AARVIS_UNIT_NAME AARVIS_UNIT_EXEC
         conflicts AARVIS_UNIT_AFFINITY)
  set(AARVIS_UNIT_CONFLICTS "# One firmware at a time (the same camera and CAN bus).\nConflicts=${conflicts}")
  set(dir ${gen}/${AARVIS_UNIT_PACKAGE})
  configure_file(${pkg}/aarvis.service.in ${dir}/${AARVIS_UNIT_NAME} @ONLY)
  install(FILES ${dir}/${AARVIS_UNIT_NAME} DESTINATION ${AARVIS_UNIT_DIR} COMPONENT ${component})
  foreach(script postinst prerm postrm)
    configure_file(${pkg}/${script}.in ${dir}/${script} @ONLY
                   FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                    WORLD_READ WORLD_EXECUTE)
  endforeach()
endfunction()

if(AARVIS_RT_CPU GREATER_EQUAL 0)
  set(affinity "# The process starts on rt_cpu, where the flight thread is pinned.\nCPUAffinity=${AARVIS_RT_CPU}")
else()
  set(affinity "# rt_cpu = -1 in the config: no CPU affinity.")
endif()
aarvis_arm64_unit(aarvis target aarvis.service aarvis-fw aarvis-libcamera.service "${affinity}")
configure_file(${pkg}/conffiles.in ${gen}/aarvis/conffiles @ONLY)

# Static executables (the aarch64 build) need no runtime libraries; a host
# build's are dynamic: dpkg-shlibdeps adds their libraries.
if(AARVIS_STATIC_EXECUTABLES)
  set(target_shlibdeps)
  set(target_overrides LINTIAN_OVERRIDES ${pkg}/aarvis.lintian-overrides)
else()
  set(target_shlibdeps SHLIBDEPS)
  set(target_overrides)
endif()
aarvis_deb_package(target NAME aarvis ${target_shlibdeps}
  SUMMARY "drogue-tracking sensor firmware for the arm64-mc mission computer"
  DESCRIPTION "aarvis tracks a refuelling drogue with one camera and sends its position on\nCAN. This package holds the firmware (aarvis-fw, V4L2 camera), the CAN\nmonitor, the board configuration and the supervised systemd service."
  # The CAN link is set up with ip (docs/target.md).
  DEPENDS iproute2
  RECOMMENDS can-utils
  SUGGESTS v4l-utils rt-tests
  CONFLICTS aarvis-ground
  CONTROL_EXTRA ${gen}/aarvis/conffiles ${gen}/aarvis/postinst ${gen}/aarvis/prerm
                ${gen}/aarvis/postrm
  ${target_overrides})

if(TARGET aarvis-fw-libcamera)
  install(TARGETS aarvis-fw-libcamera RUNTIME DESTINATION bin COMPONENT libcamera)
  aarvis_man_page(aarvis-fw-libcamera COMPONENTS libcamera
    SUMMARY "aarvis flight firmware with the libcamera camera backend"
    DESCRIPTION "aarvis-fw-libcamera is aarvis-fw(1) for cameras that need libcamera\n(board.camera_backend libcamera in the configuration), started by\naarvis-libcamera.service; same options, same configuration file."
    DOCS "docs/target.md, The libcamera firmware variant"
    FILES "${fw_files}"
    SEE_ALSO "aarvis-fw(1), cam(1)")
  aarvis_arm64_unit(aarvis-libcamera libcamera aarvis-libcamera.service aarvis-fw-libcamera
                    aarvis.service
                    "# No CPUAffinity: libcamera's own threads stay off the flight CPU;\n# the flight thread pins itself to rt_cpu.")
  if(CMAKE_CROSSCOMPILING)
    # dpkg-shlibdeps cannot see the arm64 libraries (a dpkg -x sysroot), so
    # the dependencies are written out: Debian 12's libcamera and the C++
    # runtime the cross toolchain links against.
    set(libcamera_depends "aarvis (= ${PROJECT_VERSION})" "libcamera0.0.3" "libcamera-ipa"
                          "libc6 (>= 2.36)" "libstdc++6 (>= 12)" "libgcc-s1 (>= 3.0)")
    set(libcamera_shlibdeps)
    set(libcamera_overrides LINTIAN_OVERRIDES ${pkg}/aarvis-libcamera.lintian-overrides)
  else()
    set(libcamera_depends "aarvis (= ${PROJECT_VERSION})" "libcamera-ipa")
    set(libcamera_shlibdeps SHLIBDEPS)
    set(libcamera_overrides)
  endif()
  aarvis_deb_package(libcamera NAME aarvis-libcamera ${libcamera_shlibdeps}
    SUMMARY "aarvis firmware for cameras that need libcamera"
    DESCRIPTION "aarvis-fw-libcamera is the aarvis firmware with the libcamera camera backend\n(board.camera_backend libcamera), run by aarvis-libcamera.service\ninstead of aarvis.service, with the same configuration file."
    DEPENDS ${libcamera_depends}
    CONTROL_EXTRA ${gen}/aarvis-libcamera/postinst ${gen}/aarvis-libcamera/prerm
                  ${gen}/aarvis-libcamera/postrm
    ${libcamera_overrides})
endif()
