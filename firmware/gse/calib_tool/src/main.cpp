// aarvis-calib: check a calibration file, or convert ROS camera_info to
// OpenCV YAML. Exit 0 ok (warnings printed), 1 refused / I-O error, 2 usage,
// 3 checked with warnings and --strict.
#include <cstdio>
#include <cstring>
#include <string>

#include "calib_check.hpp"

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "check") == 0) {
    const bool strict = argc == 4 && std::strcmp(argv[3], "--strict") == 0;
    const aarvis::calib_tool::CheckReport r = aarvis::calib_tool::check(argv[2]);
    (void)std::fputs(aarvis::calib_tool::format_report(r).c_str(), r.loaded ? stdout : stderr);
    if (!r.loaded) return 1;
    return strict && !r.warnings.empty() ? 3 : 0;
  }
  if (argc == 4 && std::strcmp(argv[1], "convert") == 0) {
    const std::string e = aarvis::calib_tool::convert_to_opencv(argv[2], argv[3]);
    if (!e.empty()) {
      (void)std::fprintf(stderr, "aarvis-calib: %s\n", e.c_str());
      return 1;
    }
    (void)std::printf("wrote %s (OpenCV FileStorage)\n", argv[3]);
    return 0;
  }
  (void)std::fprintf(stderr,
                     "usage: aarvis-calib check FILE [--strict]   validate, print, sanity checks\n"
                     "       aarvis-calib convert IN OUT          ROS camera_info (or OpenCV) -> "
                     "OpenCV YAML\n");
  return argc > 1 && std::strcmp(argv[1], "--help") == 0 ? 0 : 2;
}
