// aarvis-calib: check a calibration file, or convert ROS camera_info to
// OpenCV YAML (calib_check.hpp: run()).
#include <cstdio>
#include <string>
#include <vector>

#include "calib_check.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  std::string out;
  std::string err;
  const int rc = aarvis::calib_tool::run(args, out, err);
  (void)std::fputs(out.c_str(), stdout);
  (void)std::fputs(err.c_str(), stderr);
  return rc;
}
