#include "aarvis/sim/camera_effects.hpp"

#include <algorithm>
#include <stdexcept>

namespace aarvis::sim {

ExposureProfile::ExposureProfile(std::vector<Point> points) : points_(std::move(points)) {
  for (std::size_t i = 1; i < points_.size(); ++i) {
    if (points_[i].t_s < points_[i - 1].t_s) {
      throw std::invalid_argument("ExposureProfile: times must not decrease");
    }
  }
}

double ExposureProfile::gain(double t_s) const noexcept {
  if (points_.empty()) return 1.0;
  if (t_s < points_.front().t_s) return points_.front().gain;
  // Last point with time <= t (a step takes the later point's gain).
  std::size_t i = 0;
  while (i + 1 < points_.size() && points_[i + 1].t_s <= t_s) ++i;
  if (i + 1 == points_.size()) return points_.back().gain;
  const Point& a = points_[i];
  const Point& b = points_[i + 1];
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.gain + (b.gain - a.gain) * f;
}

}  // namespace aarvis::sim
