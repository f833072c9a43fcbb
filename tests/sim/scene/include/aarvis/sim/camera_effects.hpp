#pragma once
// Camera effects applied after the scene is composed: exposure (a gain
// profile over time with steps and ramps), vignetting, motion blur from the
// drogue's frame-to-frame image motion over the shutter time, and sensor
// noise (read noise plus shot noise growing with the square root of the
// signal).
#include <vector>

namespace aarvis::sim {

// Piecewise-linear exposure gain over time. Two points at the same time make
// a step; gain before the first point is the first gain, after the last the
// last gain.
class ExposureProfile {
 public:
  struct Point {
    double t_s;
    double gain;
  };
  ExposureProfile() = default;
  explicit ExposureProfile(std::vector<Point> points);
  double gain(double t_s) const noexcept;
  const std::vector<Point>& points() const noexcept { return points_; }

 private:
  std::vector<Point> points_;
};

struct CameraEffects {
  bool enabled = true;            // false: ideal image (no blur, noise, vignetting; gain 1)
  double read_noise_grey = 1.5;   // sigma of the read noise, grey levels
  double shot_noise_gain = 0.12;  // shot noise sigma = gain * sqrt(signal)
  double vignetting = 0.22;       // relative brightness loss at the image corners
  double shutter_s = 0.006;       // exposure time: motion blur length
  ExposureProfile exposure;       // gain over time (default: 1)
};

}  // namespace aarvis::sim
