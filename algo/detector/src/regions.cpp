#include "aarvis/detector/regions.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

#include "aarvis/imaging/kernels.hpp"

namespace aarvis::detector {

namespace {

constexpr int kDx[4] = {1, -1, 0, 0};
constexpr int kDy[4] = {0, 0, 1, -1};

// Visits the free and occluded contour points of region `label`: for each
// region pixel and each 4-neighbour outside the region, calls
// f(mx, my, occluded) with the midpoint of the two pixels.
//
// Two loops with the same calls in the same order (the fits sum in double, so
// the order is part of the result). When the region's box grown by one pixel
// lies inside the labelled area (hence inside the image), no neighbour is off
// the image or the area and the general loop's bounds tests are all false:
// visit_inner() drops them and takes each row's per-pixel answer from a SIMD
// kernel (kernels::contour_flags_row), so that interior and outside pixels
// cost one byte test.
template <typename F>
void visit_inner(const Region& r, int label, LabelImage labels, imaging::ConstImageU8 mask,
                 F&& f) noexcept {
  const bool use_mask = !mask.empty();
  const auto lab = static_cast<std::uint16_t>(label);
  constexpr int kChunk = 64;  // flags of up to 64 pixels at a time (stack: 64 bytes)
  std::uint8_t flags[kChunk];
  for (int y = r.min_y; y <= r.max_y; ++y) {
    for (int x0 = r.min_x; x0 <= r.max_x; x0 += kChunk) {
      const int n = r.max_x + 1 - x0 < kChunk ? r.max_x + 1 - x0 : kChunk;
      // Per pixel: 0 outside the region, else which neighbours give a free
      // (bit d) or an occluded (bit 4 + d) point (kernels.hpp, SIMD).
      imaging::kernels::contour_flags_row(
          labels.row(y - 1) + x0, labels.row(y) + x0, labels.row(y + 1) + x0,
          use_mask ? mask.row(y - 1) + x0 : nullptr, use_mask ? mask.row(y) + x0 : nullptr,
          use_mask ? mask.row(y + 1) + x0 : nullptr, lab, flags, n);
      for (int i = 0; i < n; ++i) {
        if ((i & 7) == 0 && i + 8 <= n) {  // eight pixels without a point: one test
          std::uint64_t eight = 0;
          std::memcpy(&eight, flags + i, sizeof eight);
          if (eight == 0) {
            i += 7;
            continue;
          }
        }
        const unsigned fl = flags[i];
        if (fl == 0) continue;
        const int x = x0 + i;
        for (int d = 0; d < 4; ++d) {
          if ((fl & (0x11U << d)) == 0) continue;
          const float mx = static_cast<float>(x) + 0.5F * static_cast<float>(kDx[d]);
          const float my = static_cast<float>(y) + 0.5F * static_cast<float>(kDy[d]);
          f(mx, my, (fl & (16U << d)) != 0);
        }
      }
    }
  }
}

template <typename F>
std::int64_t visit_contour(const Region& r, int label, LabelImage labels,
                           imaging::ConstImageU8 mask, const imaging::Rect& area, int image_w,
                           int image_h, F&& f) noexcept {
  const bool use_mask = !mask.empty();
  if (r.max_x < r.min_x || r.max_y < r.min_y) return 0;
  if (r.min_x > area.x && r.min_y > area.y && r.max_x + 1 < area.right() &&
      r.max_y + 1 < area.bottom()) {
    visit_inner(r, label, labels, mask, f);
    return static_cast<std::int64_t>(r.box_width()) * r.box_height();
  }
  std::int64_t scanned = 0;
  for (int y = r.min_y; y <= r.max_y; ++y) {
    const std::uint16_t* row = labels.row(y);
    for (int x = r.min_x; x <= r.max_x; ++x) {
      ++scanned;
      if (row[x] != label) continue;
      for (int d = 0; d < 4; ++d) {
        const int qx = x + kDx[d];
        const int qy = y + kDy[d];
        const float mx = static_cast<float>(x) + 0.5F * static_cast<float>(kDx[d]);
        const float my = static_cast<float>(y) + 0.5F * static_cast<float>(kDy[d]);
        // Outside the image or on the probe: occluded. Outside the labelled
        // area or another label: free contour. Same region: no point.
        const bool off_image = qx < 0 || qy < 0 || qx >= image_w || qy >= image_h;
        const bool off_area =
            !off_image && (qx < area.x || qy < area.y || qx >= area.right() || qy >= area.bottom());
        const bool probe = !off_image && !off_area && use_mask && mask.at(qx, qy) != 0;
        if (off_image || probe) {
          f(mx, my, true);
        } else if (off_area || labels.at(qx, qy) != label) {
          f(mx, my, false);
        }
      }
    }
  }
  return scanned;
}

}  // namespace

std::uint16_t RegionTable::find(std::uint16_t a) noexcept {
  for (int i = 0; i < kMaxLabels && parent_[a] != a; ++i) {
    parent_[a] = parent_[parent_[a]];
    a = parent_[a];
  }
  return a;
}

int RegionTable::label(imaging::ConstImageU8 grey, imaging::ConstImageU8 mask,
                       const imaging::Rect& area, int threshold, LabelImage labels) noexcept {
  // Runs of dark pixels instead of pixels: the same sets and the same
  // provisional labels in the same order, so the same final labels, regions
  // and overflow as label_by_pixel(). There a pixel takes a new label only
  // if it has no labelled neighbour to the left, up-left, up or up-right,
  // i.e. the first pixel of a run with no dark pixel above it (columns a - 1
  // .. a + 1); every other pixel joins the sets of its labelled neighbours.
  // Here such a run takes the new label, and each run joins the sets of the
  // runs above that touch columns a - 1 .. b + 1 (8-adjacent). The smaller
  // label is the root either way, so a component's root is the label of
  // its first pixel and the final labels number components in raster order
  // of their first pixel, as before. When the table would overflow, the
  // per-pixel labelling runs instead (which pixels it leaves unlabelled is
  // its own rule).
  count_ = 0;
  overflow_ = false;
  area_ = intersect(area, grey.bounds());
  image_w_ = grey.width();
  image_h_ = grey.height();
  if (area_.empty() || labels.width() != grey.width() || labels.height() != grey.height() ||
      area_.width > 2 * kMaxRowRuns - 1) {
    return label_by_pixel(grey, mask, area, threshold, labels);
  }
  const bool use_mask =
      !mask.empty() && mask.width() == grey.width() && mask.height() == grey.height();
  const int x0 = area_.x;
  const int n = area_.width;
  int next = 1;
  parent_[0] = 0;
  Run* above = runs_[0];
  Run* cur = runs_[1];
  int n_above = 0;
  constexpr std::uint64_t kAllDark = 0x0101010101010101ULL;
  for (int y = area_.y; y < area_.bottom(); ++y) {
    const std::uint8_t* g = grey.row(y);
    std::uint16_t* l = labels.row(y);
    // Dark pixels of the row (kernels.hpp, SIMD), one byte each.
    imaging::kernels::dark_flags_row(g + x0, use_mask ? mask.row(y) + x0 : nullptr, threshold,
                                     dark_, n);
    int n_cur = 0;
    int j = 0;  // first run above that may touch the current run
    int i = 0;
    while (i < n) {
      std::uint64_t eight = 0;
      while (i + 8 <= n && (std::memcpy(&eight, dark_ + i, sizeof eight), eight == 0)) i += 8;
      while (i < n && dark_[i] == 0) ++i;
      if (i >= n) break;
      const int a = i;
      while (i + 8 <= n && (std::memcpy(&eight, dark_ + i, sizeof eight), eight == kAllDark))
        i += 8;
      while (i < n && dark_[i] != 0) ++i;
      const int b = i - 1;  // the run is a .. b (area columns)
      // Runs above touching a - 1 .. b + 1 (sorted, disjoint).
      while (j < n_above && above[j].end < a - 1) ++j;
      std::uint16_t best = 0;
      if (j >= n_above || above[j].start > a + 1) {  // nothing above a - 1 .. a + 1
        if (next >= kMaxLabels) return label_by_pixel(grey, mask, area, threshold, labels);
        best = static_cast<std::uint16_t>(next);
        parent_[next] = best;
        ++next;
      }
      for (int k = j; k < n_above && above[k].start <= b + 1; ++k) {
        const std::uint16_t r = find(above[k].label);
        if (best == 0) {
          best = r;
        } else if (r != best) {
          // Union: the smaller label is the root, so roots precede members.
          if (r < best) {
            parent_[best] = r;
            best = r;
          } else {
            parent_[r] = best;
          }
        }
      }
      cur[n_cur++] = Run{a, b, best};
    }
    // The row's labels: 0, then each run's provisional label.
    int x = 0;
    for (int k = 0; k < n_cur; ++k) {
      for (; x < cur[k].start; ++x) l[x0 + x] = 0;
      for (; x <= cur[k].end; ++x) l[x0 + x] = cur[k].label;
    }
    for (; x < n; ++x) l[x0 + x] = 0;
    Run* t = above;
    above = cur;
    cur = t;
    n_above = n_cur;
  }
  return resolve(labels, next);
}

int RegionTable::label_by_pixel(imaging::ConstImageU8 grey, imaging::ConstImageU8 mask,
                                const imaging::Rect& area, int threshold,
                                LabelImage labels) noexcept {
  count_ = 0;
  overflow_ = false;
  area_ = intersect(area, grey.bounds());
  image_w_ = grey.width();
  image_h_ = grey.height();
  if (area_.empty() || labels.width() != grey.width() || labels.height() != grey.height()) {
    area_ = imaging::Rect{};
    return 0;
  }
  const bool use_mask =
      !mask.empty() && mask.width() == grey.width() && mask.height() == grey.height();
  const int x0 = area_.x;
  const int x1 = area_.right();
  int next = 1;
  parent_[0] = 0;

  // Pass 1: provisional labels, equivalences in the union-find table.
  for (int y = area_.y; y < area_.bottom(); ++y) {
    const std::uint8_t* g = grey.row(y);
    const std::uint8_t* m = use_mask ? mask.row(y) : nullptr;
    std::uint16_t* l = labels.row(y);
    const std::uint16_t* up = y > area_.y ? labels.row(y - 1) : nullptr;
    // Dark pixels of the row (kernels.hpp, SIMD), 64 at a time; eight
    // background pixels in a row cost one test.
    constexpr int kChunk = 64;
    std::uint8_t dark[kChunk];
    for (int c0 = x0; c0 < x1; c0 += kChunk) {
      const int cn = x1 - c0 < kChunk ? x1 - c0 : kChunk;
      imaging::kernels::dark_flags_row(g + c0, m != nullptr ? m + c0 : nullptr, threshold, dark,
                                       cn);
      for (int i = 0; i < cn; ++i) {
        const int x = c0 + i;
        if ((i & 7) == 0 && i + 8 <= cn) {
          std::uint64_t eight = 0;
          std::memcpy(&eight, dark + i, sizeof eight);
          if (eight == 0) {
            for (int k = 0; k < 8; ++k) l[x + k] = 0;
            i += 7;
            continue;
          }
        }
        if (dark[i] == 0) {
          l[x] = 0;
          continue;
        }
        // Neighbours already labelled: left, up-left, up, up-right. Two of
        // them that are 8-adjacent to each other were joined when the later
        // one was labelled, so one find per group is enough: if `up` is set,
        // all are in its set; else left and up-left are one group and
        // up-right may be another (the only union). Same sets, same roots
        // (the smallest label), so the same final labels as a union of all.
        std::uint16_t best = 0;
        if (up != nullptr && up[x] != 0) {
          best = find(up[x]);
        } else {
          std::uint16_t a = x > x0 ? l[x - 1] : std::uint16_t{0};
          if (a == 0 && up != nullptr && x > x0) a = up[x - 1];
          const std::uint16_t b = up != nullptr && x + 1 < x1 ? up[x + 1] : std::uint16_t{0};
          if (a != 0) best = find(a);
          if (b != 0) {
            const std::uint16_t rb = find(b);
            if (best == 0) {
              best = rb;
            } else if (rb != best) {
              // Union: the smaller label is the root, so roots precede members.
              if (rb < best) {
                parent_[best] = rb;
                best = rb;
              } else {
                parent_[rb] = best;
              }
            }
          }
        }
        if (best == 0) {
          if (next < kMaxLabels) {
            best = static_cast<std::uint16_t>(next);
            parent_[next] = best;
            ++next;
          } else {
            overflow_ = true;
          }
        }
        l[x] = best;
      }
    }
  }

  return resolve(labels, next);
}

int RegionTable::resolve(LabelImage labels, int next) noexcept {
  const int x0 = area_.x;
  const int x1 = area_.right();
  // Resolve: consecutive final labels, roots first (a root is smaller than
  // every member of its set).
  final_[0] = 0;
  for (int i = 1; i < next; ++i) {
    const std::uint16_t root = find(static_cast<std::uint16_t>(i));
    if (root == i) {
      ++count_;
      final_[i] = static_cast<std::uint16_t>(count_);
      Region& r = regions_[count_];
      r = Region{};
      r.min_x = image_w_;
      r.min_y = image_h_;
      r.max_x = -1;
      r.max_y = -1;
    } else {
      final_[i] = final_[root];
    }
  }

  // Pass 2: final labels and region statistics.
  // Runs of one final label in a row update the statistics once (the same
  // integer sums as pixel by pixel).
  for (int y = area_.y; y < area_.bottom(); ++y) {
    std::uint16_t* l = labels.row(y);
    int x = x0;
    while (x < x1) {
      if (l[x] == 0) {
        // Four background pixels: one test; after four, sixteen per test
        // (short runs of background try one word only).
        std::uint64_t four = 0;
        if (x + 4 <= x1) std::memcpy(&four, l + x, sizeof four);
        if (x + 4 > x1 || four != 0) {
          ++x;
          continue;
        }
        x += 4;
        std::uint64_t q[4] = {};
        while (x + 16 <= x1 &&
               (std::memcpy(q, l + x, sizeof q), (q[0] | q[1] | q[2] | q[3]) == 0)) {
          x += 16;
        }
        continue;
      }
      const std::uint16_t p = l[x];
      const std::uint16_t f = final_[p];
      const int start = x;
      l[x] = f;
      ++x;
      // label() writes each run with one provisional label p: where the next
      // pixel has it too, eight pixels of p (two words p p p p) take one test.
      while (x < x1 && l[x] != 0) {
        if (l[x] == p) {
          const std::uint64_t pp = 0x0001000100010001ULL * p;
          const std::uint64_t ff = 0x0001000100010001ULL * f;
          std::uint64_t w[2] = {};
          if (x + 8 <= x1 && (std::memcpy(w, l + x, sizeof w), w[0] == pp && w[1] == pp)) {
            std::memcpy(l + x, &ff, 8);
            std::memcpy(l + x + 4, &ff, 8);
            x += 8;
            continue;
          }
        } else if (final_[l[x]] != f) {
          break;
        }
        l[x] = f;
        ++x;
      }
      const int len = x - start;  // pixels start .. x - 1
      Region& r = regions_[f];
      r.area += len;
      r.sum_x += static_cast<std::int64_t>(start + x - 1) * len / 2;
      r.sum_y += static_cast<std::int64_t>(y) * len;
      if (start < r.min_x) r.min_x = start;
      if (x - 1 > r.max_x) r.max_x = x - 1;
      if (y < r.min_y) r.min_y = y;
      if (y > r.max_y) r.max_y = y;
    }
  }
  return count_;
}

Shape RegionTable::shape(int label, LabelImage labels, imaging::ConstImageU8 mask) noexcept {
  Shape s;
  if (label < 1 || label > count_) return s;
  const Region& r = regions_[label];
  if (r.area <= 0) return s;
  const bool mask_ok = !mask.empty() && mask.width() == image_w_ && mask.height() == image_h_;
  const imaging::ConstImageU8 m = mask_ok ? mask : imaging::ConstImageU8{};
  const int bw = r.box_width();
  const int bh = r.box_height();
  s.aspect = static_cast<float>(bw > bh ? bw : bh) / static_cast<float>(bw > bh ? bh : bw);
  s.fill = static_cast<float>(r.area) / static_cast<float>(bw * bh);

  // Circle fit (Kasa) of the free contour, in coordinates relative to the
  // centroid for conditioning.
  const double ox = static_cast<double>(r.sum_x) / r.area;
  const double oy = static_cast<double>(r.sum_y) / r.area;
  // The normal equations sum v v^T and -z v over v = (x, y, 1): their six
  // distinct entries and three terms, each added point by point as the
  // matrix sum would (v_i v_j; a product with 1 is exact).
  double sxx = 0.0, sxy = 0.0, sx = 0.0, syy = 0.0, sy = 0.0, s1 = 0.0;
  double bx = 0.0, by = 0.0, b1 = 0.0;
  int free_points = 0;
  int occluded = 0;
  s.scanned += visit_contour(r, label, labels, m, area_, image_w_, image_h_,
                             [&](float mx, float my, bool occ) {
                               if (occ) {
                                 ++occluded;
                                 return;
                               }
                               // Kept for the residual below (the same
                               // points in the same order as a second visit).
                               if (free_points < kPointCache) {
                                 cache_x_[free_points] = mx;
                                 cache_y_[free_points] = my;
                               }
                               ++free_points;
                               const double x = static_cast<double>(mx) - ox;
                               const double y = static_cast<double>(my) - oy;
                               const double z = x * x + y * y;
                               sxx += x * x;
                               sxy += x * y;
                               sx += x;
                               syy += y * y;
                               sy += y;
                               s1 += 1.0;
                               bx -= z * x;
                               by -= z * y;
                               b1 -= z;
                             });
  s.free_points = free_points;
  s.occluded_points = occluded;
  if (free_points < 8) return s;
  Eigen::Matrix3d a;
  a << sxx, sxy, sx, sxy, syy, sy, sx, sy, s1;
  const Eigen::Vector3d b(bx, by, b1);
  const Eigen::Vector3d sol = a.ldlt().solve(b);
  const double ccx = -sol(0) / 2.0;
  const double ccy = -sol(1) / 2.0;
  const double r2 = ccx * ccx + ccy * ccy - sol(2);
  if (!(r2 > 0.25) || !std::isfinite(r2)) return s;
  const double rad = std::sqrt(r2);
  // The disc must stay near the region (a wild fit is not a circle); this
  // also bounds the disc scan below to (2 extent + 2)^2 pixels.
  const double extent = static_cast<double>(bw > bh ? bw : bh);
  if (rad > extent || std::fabs(ccx) > extent || std::fabs(ccy) > extent) {
    return s;
  }
  double sq = 0.0;
  const auto residual = [&](float mx, float my) {
    const double dx = static_cast<double>(mx) - ox - ccx;
    const double dy = static_cast<double>(my) - oy - ccy;
    const double e = std::sqrt(dx * dx + dy * dy) - rad;
    sq += e * e;
  };
  if (free_points <= kPointCache) {
    for (int i = 0; i < free_points; ++i) residual(cache_x_[i], cache_y_[i]);
  } else {  // more points than the cache: visit the box again
    s.scanned += visit_contour(r, label, labels, m, area_, image_w_, image_h_,
                               [&](float mx, float my, bool occ) {
                                 if (!occ) residual(mx, my);
                               });
  }
  s.fit_ok = true;
  s.cx = static_cast<float>(ox + ccx);
  s.cy = static_cast<float>(oy + ccy);
  s.radius = static_cast<float>(rad);
  s.residual = static_cast<float>(std::sqrt(sq / free_points) / rad);

  // Fill of the fitted disc: region pixels / pixels that could be seen.
  // Only a contour cut by the probe or the border uses it (the occluded
  // test): a free contour skips this scan.
  if (occluded == 0) return s;
  const imaging::Rect disc{
      static_cast<int>(std::floor(s.cx - s.radius)), static_cast<int>(std::floor(s.cy - s.radius)),
      static_cast<int>(2.0F * s.radius) + 2, static_cast<int>(2.0F * s.radius) + 2};
  const imaging::Rect c = intersect(disc, area_);
  int visible = 0;
  int inside = 0;
  for (int y = c.y; y < c.bottom(); ++y) {
    const std::uint16_t* l = labels.row(y);
    for (int x = c.x; x < c.right(); ++x) {
      ++s.scanned;
      const float dx = static_cast<float>(x) - s.cx;
      const float dy = static_cast<float>(y) - s.cy;
      if (dx * dx + dy * dy > s.radius * s.radius) continue;
      if (!m.empty() && m.at(x, y) != 0) continue;
      ++visible;
      if (l[x] == label) ++inside;
    }
  }
  s.disc_fill = visible > 0 ? static_cast<float>(inside) / static_cast<float>(visible) : 0.0F;
  return s;
}

int RegionTable::contour(int label, LabelImage labels, imaging::ConstImageU8 mask, float scale,
                         float offset, ContourPoint* out, int capacity) const noexcept {
  if (label < 1 || label > count_ || out == nullptr || capacity <= 0) return 0;
  const Region& r = regions_[label];
  const bool mask_ok = !mask.empty() && mask.width() == image_w_ && mask.height() == image_h_;
  const imaging::ConstImageU8 m = mask_ok ? mask : imaging::ConstImageU8{};
  std::int64_t n = 0;
  (void)visit_contour(r, label, labels, m, area_, image_w_, image_h_,
                      [&](float, float, bool occ) { n += occ ? 0 : 1; });
  if (n == 0) return 0;
  const std::int64_t cap = capacity;
  std::int64_t i = 0;
  int written = 0;
  (void)visit_contour(r, label, labels, m, area_, image_w_, image_h_,
                      [&](float mx, float my, bool occ) {
                        if (occ) return;
                        // Keep point i when floor((i + 1) c / n) steps: exactly
                        // min(c, n) points, evenly spread.
                        const bool keep = n <= cap || ((i + 1) * cap) / n > (i * cap) / n;
                        if (keep && written < capacity) {
                          out[written] = ContourPoint{scale * mx + offset, scale * my + offset};
                          ++written;
                        }
                        ++i;
                      });
  return written;
}

}  // namespace aarvis::detector
