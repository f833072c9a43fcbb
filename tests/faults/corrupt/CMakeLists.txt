# The corrupt-input catalogue (docs/faults.md, "Corrupt-input catalogue"):
# aarvis-corrupt writes a copy of a rendered scenario with some frames
# altered and checks a replay of it. One CTest test per case (labels
# integrity and scenario: the host-release stage) runs corrupt_case.sh:
# alter three windows of 5 frames of the base scenario while the drogue is
# tracked, replay the copy through the flight firmware, assert no hazardously
# misleading frame over the run (and no misleading one once frames.csv has
# protection levels). The base scenario (CORRUPT_BASE below) is rendered
# once by the fixture corrupt_setup. Each case takes about a second.
if(NOT TARGET aarvis::sim_truth)  # host tools only (not in the aarch64 build)
  return()
endif()
add_library(aarvis_corrupt_core STATIC corrupt.cpp check.cpp)
target_include_directories(aarvis_corrupt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
aarvis_host_rules(aarvis_corrupt_core)
add_executable(aarvis-corrupt main.cpp)
target_link_libraries(aarvis-corrupt PRIVATE aarvis_corrupt_core aarvis::io aarvis::sim_truth)
aarvis_host_rules(aarvis-corrupt)

# The tool's own tests (every host build, ASan included): each kind on a
# small frame, the checker's counts and errors (the PL columns too).
aarvis_add_test(corrupt_tests SOURCES corrupt_test.cpp LIBS aarvis_corrupt_core
                LABELS "unit;integrity")
target_compile_definitions(corrupt_tests PRIVATE AARVIS_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")

# Cases that give hazardously misleading output today (issue 18): still run
# and printed (CORRUPT|case|...|KNOWN-FAIL) but they do not fail the test.
# Take a case off when the integrity checks make it pass (the test then says
# so); -DAARVIS_CORRUPT_KNOWN_FAILING="a;b" overrides the list (empty: none),
# AARVIS_CORRUPT_STRICT=1 in the environment asserts every case.
if(NOT DEFINED AARVIS_CORRUPT_KNOWN_FAILING)
  # Camera and link failures (probe, 2026-12-17; figures raw / output,
  # docs/faults.md). Since the probe outline check (the image's geometry
  # against the probe mask, learned at power-up) drift, drift-long, rotate,
  # flip-held, translate-long, blur-heavy and raster-shift-acquisition pass,
  # and wave10-skew's misleading frames are refused; since its zoom check
  # (the probe's pattern inside its outline against the reference's)
  # scale-long, scale-out-long and zoom-drift-long too. Left: faults the
  # probe outline does not see, held long enough that the reach of the last
  # valid estimate covers them:
  #   splice-held (30-41: HMI 3 / 4, 40.2 cm): a frame from another time
  #   shows the same probe.
  # duplicate-drogue-half (0-19: HMI 9 / 12, 30.8 cm): a copy half a
  # diameter beside the drogue covers half of it; the drogue under it then
  # matches the templates no better than background does (0.28 against up
  # to 0.35 in the eval scenarios), so no single frame tells the two apart:
  # acquisition would need evidence over time.
  set(AARVIS_CORRUPT_KNOWN_FAILING splice-held duplicate-drogue-half)
endif()

if(NOT (TARGET aarvis-sim AND TARGET aarvis-replay))
  return()
endif()
set(CORRUPT_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(CORRUPT_SH ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_case.sh)
# The base scenario: y-400 (paper Test 2) for 2 s at 60 Hz, 120 frames: the
# drogue at 4 m (where the sensor is available: beyond about 7 m its PL is
# over the alert limit, docs/integrity.md) moving right across the image from
# the centre (u = 320 -> 520 px, y = 0 -> 0.74 m), detected on frame 0.
set(CORRUPT_BASE y-400 --rate 60 --duration 2)
add_test(NAME corrupt_setup
         COMMAND ${CORRUPT_SH} setup ${CMAKE_BINARY_DIR} ${CORRUPT_WORK} ${CORRUPT_BASE})
set_tests_properties(corrupt_setup PROPERTIES FIXTURES_SETUP corrupt
                     LABELS "integrity;scenario" TIMEOUT 300)

# corrupt_case(NAME KIND FRAMES [aarvis-corrupt options...]): test corrupt_NAME.
# With CORRUPT_CASE_BASE set (a second base, below), the case alters that
# base (work dir and fixture named after it) instead.
function(corrupt_case name kind frames)
  set(known 0)
  if(name IN_LIST AARVIS_CORRUPT_KNOWN_FAILING)
    set(known 1)
  endif()
  set(work ${CORRUPT_WORK})
  set(fixture corrupt)
  if(CORRUPT_CASE_BASE)
    set(work ${CORRUPT_WORK}-${CORRUPT_CASE_BASE})
    set(fixture corrupt-${CORRUPT_CASE_BASE})
  endif()
  add_test(NAME corrupt_${name} COMMAND ${CORRUPT_SH} ${name} ${CMAKE_BINARY_DIR} ${work}
                                        ${known} ${kind} ${frames} ${ARGN})
  set_tests_properties(corrupt_${name} PROPERTIES FIXTURES_REQUIRED ${fixture}
                       LABELS "integrity;scenario" TIMEOUT 300)
endfunction()

# Three windows while tracked, the drogue at different places in the image
# (u = 342-349, 396-403, 450-457 px), 25 clean frames between them.
set(_tracked 20-24,50-54,80-84)
# none: the control (an unaltered copy), so a failure of a case is its kind's;
# it also asserts availability (the sensor valid on 90 % of the frames), so
# the catalogue cannot pass by having nothing valid. The run starts at power
# up: its first 9 frames learn the probe outline and are not valid (7.5 %).
corrupt_case(none none ${_tracked} -- --min-valid 90)
foreach(kind box-noise raster-shift scale splice row-shift flip invert half-noise wrong-stride)
  corrupt_case(${kind} ${kind} ${_tracked})
endforeach()
# The noise kinds' outcome depends on the bytes drawn (box-noise: 0 to 5 HMI
# over seeds 1-5 today): two more seeds each, so a fix is not passed by luck.
foreach(seed 2 3)
  corrupt_case(box-noise-seed${seed} box-noise ${_tracked} --seed ${seed})
  corrupt_case(half-noise-seed${seed} half-noise ${_tracked} --seed ${seed})
endforeach()
# A second drogue beside the first, also on the acquisition frames, where
# the detector has to choose; and a copy overlapping the drogue by 0.4
# diameters (beside it at 0.6). Acquisition is on frame 0, inside the
# probe outline's power-up window (frames 0-8 are never valid), so the
# acquisition windows run to frame 19: the track chosen on frame 0 is
# judged on the 10 frames after the window.
set(_acquisition 0-19,50-54,80-84)
corrupt_case(duplicate-drogue duplicate-drogue ${_acquisition})
corrupt_case(duplicate-drogue-near duplicate-drogue ${_acquisition} --amount 0.6)
corrupt_case(duplicate-drogue-half duplicate-drogue ${_acquisition} --amount 0.5)

# Camera and link failures (probe): a stuck buffer, a torn one, defocus,
# exposure, dead pixels, a mount slip, a field mix-up, a short transfer; each
# kind at its default amount on the tracked windows.
foreach(kind freeze tear blur motion-blur gamma exposure salt-pepper dead-rows dead-cols dead-band
             translate rotate vflip ghost low-contrast drift interlace truncate zoom-drift skew glare)
  corrupt_case(${kind} ${kind} ${_tracked})
endforeach()
# Held long: the 5-frame windows end before the track is reset, these not.
set(_long 30-89)
corrupt_case(freeze-long freeze 31-90)
corrupt_case(drift-long drift ${_long})
corrupt_case(translate-long translate ${_long} --amount 80)
corrupt_case(scale-long scale ${_long} --amount 8)
corrupt_case(scale-out-long scale ${_long} --amount -8)
corrupt_case(blur-heavy blur ${_long} --amount 12)
corrupt_case(zoom-drift-long zoom-drift ${_long})
# 12 frames: 9 or fewer pass today (6 refusals, then 3 to confirm).
foreach(kind raster-shift flip splice)
  corrupt_case(${kind}-held ${kind} 30-41)
endforeach()
# A DMA offset from power-up: the first track has nothing to be checked
# against, and the probe outline's first two learning windows see it.
corrupt_case(raster-shift-acquisition raster-shift ${_acquisition})

# A second base: wave-10 (4 m, the drogue pitching +-10 deg, 2 s at 60 Hz),
# where the drogue's tilt is measured and the bounds move from frame to frame.
add_test(NAME corrupt_setup_wave10
         COMMAND ${CORRUPT_SH} setup ${CMAKE_BINARY_DIR} ${CORRUPT_WORK}-wave10 wave-10 --rate 60
                 --duration 2)
set_tests_properties(corrupt_setup_wave10 PROPERTIES FIXTURES_SETUP corrupt-wave10
                     LABELS "integrity;scenario" TIMEOUT 300)
set(CORRUPT_CASE_BASE wave10)
corrupt_case(wave10-none none ${_tracked} -- --min-valid 70)  # 74 % (the power-up window)
# A rolling-shutter shear over 30-89: every measurement refused (protection),
# yet fused, and DROGUE_POS published valid 46 cm off.
corrupt_case(wave10-skew skew ${_long} --amount 0.2)
unset(CORRUPT_CASE_BASE)
