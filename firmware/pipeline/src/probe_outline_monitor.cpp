#include "aarvis/pipeline/probe_outline_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdlib>

#include <Eigen/Dense>

namespace aarvis::pipeline {
namespace {

constexpr int kNoEdge = ProbeOutlinePoint::kNotLearned;
constexpr int kSteps = 2 * ProbeOutlineMonitor::kReach + 1;
constexpr double kPi = 3.14159265358979323846;
// The 8 directions around +x, in 45 degree steps.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

bool on_mask(imaging::ConstImageU8 m, int x, int y) noexcept {
  return x >= 0 && y >= 0 && x < m.width() && y < m.height() && m.at(x, y) != 0;
}

// The outline's outward unit normal at (x, y), from the mask's first moment
// over a 7x7 window: finer than the 8 search directions (the zoom check
// needs the edge's own direction: a side along a line through the image
// centre does not move under a zoom).
void outline_normal(imaging::ConstImageU8 m, int x, int y, float* nx, float* ny) noexcept {
  // About the centroid of the window's pixels inside the image, so that the
  // image's border does not read as the mask's.
  int n = 0;
  int sx = 0;
  int sy = 0;
  int on = 0;
  int gx = 0;
  int gy = 0;
  for (int j = -3; j <= 3; ++j) {
    for (int i = -3; i <= 3; ++i) {
      if (x + i < 0 || y + j < 0 || x + i >= m.width() || y + j >= m.height()) continue;
      ++n;
      sx += i;
      sy += j;
      if (m.at(x + i, y + j) == 0) continue;
      ++on;
      gx += i;
      gy += j;
    }
  }
  const float fx = static_cast<float>(gx) - static_cast<float>(on * sx) / static_cast<float>(n);
  const float fy = static_cast<float>(gy) - static_cast<float>(on * sy) / static_cast<float>(n);
  const float len = std::hypot(fx, fy);
  *nx = len > 0.0F ? -fx / len : 0.0F;
  *ny = len > 0.0F ? -fy / len : 0.0F;
}

// A mask pixel with a 4-neighbour inside the image and off the mask.
bool is_boundary(imaging::ConstImageU8 m, int x, int y) noexcept {
  if (m.at(x, y) == 0) return false;
  const int nx[4] = {x + 1, x - 1, x, x};
  const int ny[4] = {y, y, y + 1, y - 1};
  for (int i = 0; i < 4; ++i) {
    const bool inside = nx[i] >= 0 && ny[i] >= 0 && nx[i] < m.width() && ny[i] < m.height();
    if (inside && m.at(nx[i], ny[i]) == 0) return true;
  }
  return false;
}

// Index of the strongest step (first of equals), and its value.
int strongest(const int* step, int* value) noexcept {
  int best = 0;
  for (int i = 1; i < kSteps; ++i) {
    if (step[i] > step[best]) best = i;
  }
  *value = step[best];
  return best;
}

}  // namespace

const char* probe_outline_name(ProbeOutline s) noexcept {
  switch (s) {
    case ProbeOutline::Off: return "off";
    case ProbeOutline::Learning: return "learning";
    case ProbeOutline::Unmonitored: return "unmonitored";
    case ProbeOutline::InPlace: return "in-place";
    case ProbeOutline::Moved: return "moved";
  }
  return "?";
}

void ProbeOutlineMonitor::configure(imaging::ConstImageU8 probe_mask, bool enabled) noexcept {
  count_ = 0;
  state_ = ProbeOutline::Off;
  moved_frames_ = 0;
  relearns_ = 0;
  last_edges_ = 0;
  last_share_ = 0.0F;
  zoom_.clear();
  width_ = probe_mask.width();
  height_ = probe_mask.height();
  if (!enabled || probe_mask.empty()) return;
  int boundary = 0;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) boundary += is_boundary(probe_mask, x, y) ? 1 : 0;
  }
  if (boundary == 0) return;
  const int every = (boundary + kMaxPoints - 1) / kMaxPoints;  // spread along the raster
  const int reach = kReach + 1;
  int seen = 0;
  for (int y = 0; y < height_ && count_ < kMaxPoints; ++y) {
    for (int x = 0; x < width_ && count_ < kMaxPoints; ++x) {
      if (!is_boundary(probe_mask, x, y)) continue;
      if (seen++ % every != 0) continue;
      // Outward normal: minus the mask's gradient over the 3x3 neighbourhood.
      int gx = 0;
      int gy = 0;
      for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
          const int v = on_mask(probe_mask, x + i, y + j) ? 1 : 0;
          gx += i * v;
          gy += j * v;
        }
      }
      if (gx == 0 && gy == 0) continue;  // a one-pixel line: no side
      const double angle = std::atan2(static_cast<double>(-gy), static_cast<double>(-gx));
      const int dir = (static_cast<int>(std::lround(angle / (kPi / 4.0))) + 8) % 8;
      const int dx = kDx[dir];
      const int dy = kDy[dir];
      // Every sample of the search inside the image.
      const int x0 = x - reach * dx;
      const int y0 = y - reach * dy;
      const int x1 = x + reach * dx;
      const int y1 = y + reach * dy;
      if (x0 < 0 || y0 < 0 || x1 < 0 || y1 < 0 || x0 >= width_ || x1 >= width_ ||
          y0 >= height_ || y1 >= height_) {
        continue;
      }
      Point& p = points_[count_++];
      int depth = 0;  // mask pixels inward along the normal (the zoom check's reach)
      const int deepest = ProbeZoomCheck::kProfileLength + kReach + 1;
      while (depth < deepest && on_mask(probe_mask, x - (depth + 1) * dx, y - (depth + 1) * dy)) {
        ++depth;
      }
      p.depth = static_cast<std::int8_t>(depth);
      outline_normal(probe_mask, x, y, &p.normal_x, &p.normal_y);
      p.x = static_cast<std::int16_t>(x);
      p.y = static_cast<std::int16_t>(y);
      p.dx = static_cast<std::int8_t>(dx);
      p.dy = static_cast<std::int8_t>(dy);
    }
  }
  if (count_ < kMinPoints) {
    count_ = 0;
    return;
  }
  windows_ = 0;
  start_learning();
}

void ProbeOutlineMonitor::start_learning() noexcept {
  for (int i = 0; i < count_; ++i) {
    points_[i].learned = kNoEdge;
    edge_frames_[i] = 0;
    std::fill(std::begin(votes_[i]), std::end(votes_[i]), std::uint8_t{0});
  }
  window_frames_ = 0;
  moved_run_ = 0;
  zoom_.clear();
  state_ = ProbeOutline::Learning;
}

void ProbeOutlineMonitor::steps(imaging::ConstImageU8 frame, const Point& p, int* out) noexcept {
  for (int s = -kReach; s <= kReach; ++s) {
    const int a = frame.at(p.x + (s + 1) * p.dx, p.y + (s + 1) * p.dy);
    const int b = frame.at(p.x + (s - 1) * p.dx, p.y + (s - 1) * p.dy);
    out[s + kReach] = std::abs(a - b);
  }
}

int ProbeOutlineMonitor::learned_points() const noexcept {
  int n = 0;
  for (int i = 0; i < count_; ++i) n += points_[i].learned != kNoEdge ? 1 : 0;
  return n;
}

ProbeOutline ProbeOutlineMonitor::observe(imaging::ConstImageU8 frame) noexcept {
  accepted_after_refusals_ = false;
  if (state_ == ProbeOutline::Off) return state_;
  if (frame.width() != width_ || frame.height() != height_) return ProbeOutline::Unmonitored;
  state_ = state_ == ProbeOutline::Learning ? learn(frame) : check(frame);
  return state_;
}

ProbeOutline ProbeOutlineMonitor::learn(imaging::ConstImageU8 frame) noexcept {
  int step[kSteps];
  for (int i = 0; i < count_; ++i) {
    steps(frame, points_[i], step);
    int value = 0;
    const int s = strongest(step, &value);
    if (value < kMinStep) continue;
    ++votes_[i][s];
    ++edge_frames_[i];
  }
  if (++window_frames_ < kLearnFrames) return ProbeOutline::Learning;
  // Each point's offset: the s whose votes with its two neighbours' are the
  // most, if they reach kLearnAgree.
  int learned = 0;
  int with_edges = 0;
  for (int i = 0; i < count_; ++i) {
    with_edges += edge_frames_[i] >= kLearnAgree ? 1 : 0;
    int best = 0;
    int best_s = kNoEdge;
    for (int s = 0; s < kSteps; ++s) {
      int v = votes_[i][s];
      if (s > 0) v += votes_[i][s - 1];
      if (s + 1 < kSteps) v += votes_[i][s + 1];
      if (v > best) {
        best = v;
        best_s = s - kReach;
      }
    }
    points_[i].learned = static_cast<std::int8_t>(best >= kLearnAgree ? best_s : kNoEdge);
    learned += best >= kLearnAgree ? 1 : 0;
  }
  if (windows_ < kMaxLearnWindows) ++windows_;
  if (learned >= kMinPoints && fits_mask()) {
    zoom_.start(points_, count_, width_, height_);
    moved_run_ = 0;
    accepted_after_refusals_ = refused_since_reference_;
    refused_since_reference_ = false;
    return ProbeOutline::InPlace;
  }
  refused_since_reference_ = true;
  // At power-up, no contrast along the outline: nothing to check by; edges
  // that do not hold still: learn again, a few windows at most. A reference
  // that was learned once shows the probe has edges: re-learning goes on
  // until the image holds still again (the frames stay refused meanwhile).
  if (relearns_ == 0 && (with_edges < kMinPoints || windows_ >= kMaxLearnWindows)) {
    count_ = 0;
    return ProbeOutline::Off;
  }
  start_learning();
  return ProbeOutline::Learning;
}

// The learned offsets against the mask, in pixels: o_i |m_i| = c + d . m_i
// / |m_i| by least squares over the learned points (m_i the point's normal
// step, (1, 0) or (1, 1) and their turns, so o_i steps are o_i |m_i| px). A
// uniform c is a mask drawn loose or tight; d is the image shifted against
// the mask, and the residuals a shape that is not the mask's (rotated,
// zoomed, another scene). Accepted: |d| <= kMaxMaskShift and kMinFitShare of
// the points within kMaxFitResidual of the fit.
bool ProbeOutlineMonitor::fits_mask() noexcept {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  int n = 0;
  for (int i = 0; i < count_; ++i) {
    const Point& p = points_[i];
    if (p.learned == kNoEdge) continue;
    const double len = std::hypot(static_cast<double>(p.dx), static_cast<double>(p.dy));
    const Eigen::Vector3d row(1.0, p.dx / len, p.dy / len);
    a += row * row.transpose();
    b += row * (static_cast<double>(p.learned) * len);
    ++n;
  }
  // Normals all one way: a shift along them cannot be told from looseness.
  if (n < kMinPoints || !(std::fabs(a.determinant()) > 1e-6 * n * n * n)) return false;
  const Eigen::Vector3d x = a.ldlt().solve(b);
  mask_shift_px_ = static_cast<float>(std::hypot(x[1], x[2]));
  int near = 0;
  for (int i = 0; i < count_; ++i) {
    const Point& p = points_[i];
    if (p.learned == kNoEdge) continue;
    const double len = std::hypot(static_cast<double>(p.dx), static_cast<double>(p.dy));
    const double fit = x[0] + (x[1] * p.dx + x[2] * p.dy) / len;
    const double residual = std::fabs(static_cast<double>(p.learned) * len - fit);
    near += residual <= static_cast<double>(kMaxFitResidual) ? 1 : 0;
  }
  mask_fit_share_ = static_cast<float>(near) / static_cast<float>(n);
  return mask_shift_px_ <= kMaxMaskShift && mask_fit_share_ >= kMinFitShare;
}

ProbeOutline ProbeOutlineMonitor::check(imaging::ConstImageU8 frame) noexcept {
  int step[kSteps];
  int edges = 0;
  int in_place = 0;
  int learned = 0;
  for (int i = 0; i < count_; ++i) {
    const Point& p = points_[i];
    if (p.learned == kNoEdge) continue;
    ++learned;
    steps(frame, p, step);
    int value = 0;
    (void)strongest(step, &value);
    if (value < kMinStep) continue;
    ++edges;
    const int at = p.learned + kReach;
    int near = step[at];
    if (at > 0 && step[at - 1] > near) near = step[at - 1];
    if (at + 1 < kSteps && step[at + 1] > near) near = step[at + 1];
    if (near >= kMinStep && kMaxStrongerBy * near >= value) ++in_place;
  }
  last_edges_ = edges;
  last_share_ = learned > 0 ? static_cast<float>(in_place) / static_cast<float>(learned) : 0.0F;
  // Moved: under kMinShare of the learned outline shows its edge in place
  // (the probe went elsewhere, or the frame has no probe: a blank or
  // foreign image, a defocused one), or the image is zoomed.
  const bool share_ok = static_cast<float>(in_place) >= kMinShare * static_cast<float>(learned);
  const bool zoomed = zoom_.observe(frame, share_ok);
  if (share_ok && !zoomed) {
    moved_run_ = 0;
    return ProbeOutline::InPlace;
  }
  ++moved_frames_;
  refused_since_reference_ = true;
  if (share_ok) {  // refused for the zoom alone: never re-learned (see the header)
    moved_run_ = 0;
    return ProbeOutline::Moved;
  }
  if (++moved_run_ >= kRelearnAfter) {
    ++relearns_;
    windows_ = 0;
    start_learning();
    return ProbeOutline::Learning;
  }
  return ProbeOutline::Moved;
}

}  // namespace aarvis::pipeline
