#include "aarvis/sim/calib_yaml.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace aarvis::sim {

std::string calib_yaml_text(const pose::CameraIntrinsics& k) {
  char buf[1024];
  (void)std::snprintf(buf, sizeof buf,
                      "%%YAML:1.0\n"
                      "---\n"
                      "image_width: %d\n"
                      "image_height: %d\n"
                      "camera_matrix: !!opencv-matrix\n"
                      "   rows: 3\n"
                      "   cols: 3\n"
                      "   dt: d\n"
                      "   data: [ %.10g, 0., %.10g, 0., %.10g, %.10g, 0., 0., 1. ]\n"
                      "distortion_coefficients: !!opencv-matrix\n"
                      "   rows: 1\n"
                      "   cols: 5\n"
                      "   dt: d\n"
                      "   data: [ %.10g, %.10g, %.10g, %.10g, %.10g ]\n",
                      k.width, k.height, k.fx, k.cx, k.fy, k.cy, k.k1, k.k2, k.p1, k.p2, k.k3);
  return buf;
}

void write_calib_yaml(const std::string& path, const pose::CameraIntrinsics& k) {
  std::ofstream f(path, std::ios::binary);
  const std::string text = calib_yaml_text(k);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!f) throw std::runtime_error(path + ": cannot write the calibration file");
}

}  // namespace aarvis::sim
