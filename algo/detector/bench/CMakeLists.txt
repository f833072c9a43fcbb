# bench_detector_vs_opencv: our detector side by side with OpenCV's
# cv::matchTemplate on the same edge images and templates. OpenCV is a
# reference only: found here, for this host benchmark, never linked into
# algo/ or firmware/. Skipped with a message when cross-compiling or when
# libopencv-dev is not installed.
# The source is in tools/: host-only code, exempt from the flight-path grep.
if(CMAKE_CROSSCOMPILING OR NOT AARVIS_HOST_TOOLS)
  return()
endif()
find_package(OpenCV QUIET COMPONENTS core imgproc)
if(NOT OpenCV_FOUND)
  message(STATUS "bench_detector_vs_opencv: OpenCV not found (apt libopencv-dev), skipped")
  return()
endif()
add_executable(bench_detector_vs_opencv tools/bench_detector_vs_opencv.cpp ../test/synth.cpp)
target_include_directories(bench_detector_vs_opencv PRIVATE ../test)
target_include_directories(bench_detector_vs_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bench_detector_vs_opencv PRIVATE aarvis::detector opencv_core opencv_imgproc)
aarvis_host_rules(bench_detector_vs_opencv)
