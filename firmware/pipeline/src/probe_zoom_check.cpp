#include "aarvis/pipeline/probe_zoom_check.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace aarvis::pipeline {

float ProbeZoomCheck::zoom_of(int z) noexcept {
  const int step = kFirstStep + z / 2;
  return static_cast<float>(z % 2 == 0 ? -step : step) * kZoomStep;
}

void ProbeZoomCheck::clear() noexcept {
  count_ = 0;
  frames_ = 0;
  active_ = false;
  zoom_ = 0.0F;
  score_ = 0.0F;
}

void ProbeZoomCheck::start(const ProbeOutlinePoint* outline, int count, int width,
                           int height) noexcept {
  clear();
  const float cx = 0.5F * static_cast<float>(width - 1);
  const float cy = 0.5F * static_cast<float>(height - 1);
  const float max_zoom = static_cast<float>(kLastStep) * kZoomStep;
  for (int i = 0; i < std::min(count, kMaxPoints); ++i) {
    const ProbeOutlinePoint& p = outline[i];
    if (p.learned == ProbeOutlinePoint::kNotLearned) continue;
    // The first sample: inside the learned edge and on the mask, never the
    // boundary pixel itself (a learned edge outside the mask may be the
    // background's).
    const int first = std::min<int>(p.learned, 0) - 1;
    int length = 0;
    while (length < kProfileLength) {
      const int t = first - length;
      const int x = p.x + t * p.dx;
      const int y = p.y + t * p.dy;
      if (t < -p.depth || x < 0 || y < 0 || x >= width || y >= height) break;
      ++length;
    }
    const float qx = static_cast<float>(p.x + p.learned * p.dx) - cx;
    const float qy = static_cast<float>(p.y + p.learned * p.dy) - cy;
    // Steps along n a unit zoom moves the edge; an edge whose own normal is
    // far off the search direction is not tested.
    const float along =
        static_cast<float>(p.dx) * p.normal_x + static_cast<float>(p.dy) * p.normal_y;
    const float lever = along >= kMinAlong ? (qx * p.normal_x + qy * p.normal_y) / along : 0.0F;
    // Moved kMinShift by some zoom searched, with kProfile + 1 samples left.
    if (std::fabs(lever) * max_zoom < kMinShift ||
        length < kProfile + 1 + static_cast<int>(kMinShift)) {
      continue;
    }
    Profile& r = profiles_[count_++];
    r.x = static_cast<std::int16_t>(p.x + first * p.dx);
    r.y = static_cast<std::int16_t>(p.y + first * p.dy);
    r.dx = static_cast<std::int8_t>(-p.dx);
    r.dy = static_cast<std::int8_t>(-p.dy);
    r.length = static_cast<std::int8_t>(length);
    r.lever = lever;
    std::fill(std::begin(r.mean), std::end(r.mean), 0.0F);
  }
  active_ = true;
}

bool ProbeZoomCheck::observe(imaging::ConstImageU8 frame, bool outline_in_place) noexcept {
  zoom_ = 0.0F;
  score_ = 0.0F;
  if (!active_) return false;
  if (frames_ < kLearnFrames) {
    if (!outline_in_place) return false;
    for (int i = 0; i < count_; ++i) {
      Profile& r = profiles_[i];
      for (int k = 0; k < r.length; ++k) {
        r.mean[k] += static_cast<float>(frame.at(r.x + k * r.dx, r.y + k * r.dy));
      }
    }
    if (++frames_ == kLearnFrames) {
      for (int i = 0; i < count_; ++i) {
        float* mean = profiles_[i].mean;
        std::transform(mean, mean + kProfileLength, mean,
                       [](float v) { return v / static_cast<float>(kLearnFrames); });
      }
    }
    return false;
  }
  // Zoomed if any zoom scores kMinScore. Which one: the best fit of those
  // (the frame's samples fit their hypothesis best), as the scores of
  // different zooms compare different samples (a zoom in uncovers the
  // background at the outline, which a zoom out's profile may resemble).
  for (int i = 0; i < count_; ++i) {  // each line read once
    const Profile& r = profiles_[i];
    for (int k = 0; k < r.length; ++k) {
      line_[i][k] = static_cast<float>(frame.at(r.x + k * r.dx, r.y + k * r.dy));
    }
  }
  float best_fit = -1.0F;
  for (int z = 0; z < kZooms; ++z) {  // the smallest |z| of equals
    float fit = 0.0F;
    const float s = score_of(z, &fit);
    const bool better = s >= kMinScore ? fit > best_fit : best_fit < 0.0F && s > score_;
    if (!better) continue;
    if (s >= kMinScore) best_fit = fit;
    score_ = s;
    zoom_ = zoom_of(z);
  }
  return zoomed();
}

float ProbeZoomCheck::score_of(int z, float* fit) const noexcept {
  const float scale = zoom_of(z);
  // Pooled over the points used, each centred: frame . frame, frame . zoomed,
  // frame . not zoomed, zoomed . zoomed, not . not.
  float cc = 0.0F;
  float cr = 0.0F;
  float cn = 0.0F;
  float rr = 0.0F;
  float nn = 0.0F;
  int used = 0;
  for (int i = 0; i < count_; ++i) {
    const Profile& r = profiles_[i];
    // The edge's move outward (steps). Content moves with it: the frame at
    // k shows the reference's k + u. Compared where both lie inside: the
    // frame from max(0, -u) on, the moved reference from max(0, u).
    const float u = scale * r.lever;
    if (std::fabs(u) < kMinShift) continue;
    // Either the frame and the still reference are read from m = -u on
    // (a zoom in), or the moved reference from u (a zoom out); the other
    // vectors from 0. One interpolation weight for the shifted ones.
    const float shift = std::fabs(u);
    const int whole = static_cast<int>(shift);
    if (whole + kProfile + 1 > r.length) continue;
    const float part = shift - static_cast<float>(whole);
    const float* line = line_[i];
    const float* mean = r.mean;
    // One pass: sums, then centred per point (x . y - sum x sum y / n).
    float sc = 0.0F;
    float sr = 0.0F;
    float sn = 0.0F;
    float scc = 0.0F;
    float scr = 0.0F;
    float scn = 0.0F;
    float srr = 0.0F;
    float snn = 0.0F;
    for (int j = 0; j < kProfile; ++j) {
      const int k = whole + j;
      const float shifted_mean = mean[k] + part * (mean[k + 1] - mean[k]);
      float c = line[j];
      float moved = shifted_mean;
      float still = mean[j];
      if (u < 0.0F) {
        c = line[k] + part * (line[k + 1] - line[k]);
        moved = mean[j];
        still = shifted_mean;
      }
      sc += c;
      sr += moved;
      sn += still;
      scc += c * c;
      scr += c * moved;
      scn += c * still;
      srr += moved * moved;
      snn += still * still;
    }
    const float n = static_cast<float>(kProfile);
    cc += scc - sc * sc / n;
    cr += scr - sc * sr / n;
    cn += scn - sc * sn / n;
    rr += srr - sr * sr / n;
    nn += snn - sn * sn / n;
    ++used;
  }
  *fit = 0.0F;
  if (used < kMinPoints || !(rr > 0.0F) || !(nn > 0.0F) || !(cc > 0.0F)) return 0.0F;
  *fit = cr / std::sqrt(cc * rr);
  const float sse_zoom = cc - (cr > 0.0F ? cr * cr / rr : 0.0F);
  const float sse_none = cc - (cn > 0.0F ? cn * cn / nn : 0.0F);
  const float dof = static_cast<float>(used * (kProfile - 1) - 1);
  const float residual = std::max(sse_zoom / dof, kMinResidualVariance);
  return (sse_none - sse_zoom) / residual;
}

}  // namespace aarvis::pipeline
