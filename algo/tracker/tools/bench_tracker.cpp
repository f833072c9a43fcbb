// bench_tracker: convergence frequency (Baker & Matthews protocol) and
// per-frame tracking time at 640x480. Prints figures; asserts nothing.
// Host-only tool (tools/: exempt from the flight-path grep; it uses the heap).
// Run on host-release: build/<dir>/algo/tracker/bench_tracker [trials] [frames]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <random>
#include <vector>

#include "aarvis/imaging/image.hpp"
#include "aarvis/tracker/tracker.hpp"
#include "drogue_render.hpp"

using aarvis::tracker::Illumination;
using aarvis::tracker::InitStatus;
using aarvis::tracker::RoiF;
using aarvis::tracker::Tracker;
using aarvis::tracker::TrackerConfig;
using aarvis::tracker::TrackResult;
using aarvis::tracker::test::Scene;

namespace {
constexpr int kW = 640;
constexpr int kH = 480;

struct Frame {
  std::vector<std::uint8_t> px = std::vector<std::uint8_t>(static_cast<std::size_t>(kW) * kH);
  aarvis::imaging::ImageU8 view() { return aarvis::imaging::ImageU8(px.data(), kW, kH); }
};

RoiF box(const Scene& s) {
  const auto b = aarvis::tracker::test::drogue_box(s);
  return RoiF{b.x, b.y, b.w, b.h};
}

TrackerConfig no_alarms(TrackerConfig c) {
  c.thr_mae = 1e9f;
  c.thr_jump_px = 1e9f;
  c.thr_jump_width_px = 1e9f;
  c.thr_in_image = 0.0f;
  return c;
}

// Baker & Matthews: perturb the true warp by Gaussian displacements of the
// ROI corners (sigma px): dx, dy of the centre and dr of the half-width, each
// N(0, sigma); converged if the final RMS corner error is below 1 px.
double convergence_rate(Tracker& t, Frame& f, const Scene& s, int levels, double sigma,
                        bool with_scale, int trials, double* mean_iters, bool smooth = true) {
  std::mt19937 rng(1234u + static_cast<unsigned>(sigma * 10));
  std::normal_distribution<double> n(0.0, sigma);
  TrackerConfig c = no_alarms(TrackerConfig{});
  c.levels = levels;
  c.smooth_pyramid = smooth;
  t.configure(c);
  int ok = 0;
  double iters = 0;
  for (int k = 0; k < trials; ++k) {
    if (t.init(f.view(), box(s)) != InitStatus::Ok) continue;
    const double dx = n(rng);
    const double dy = n(rng);
    const double dr = with_scale ? n(rng) : 0.0;
    t.set_warp(static_cast<float>(dr / s.radius), static_cast<float>(dx), static_cast<float>(dy));
    const TrackResult r = t.step(f.view());
    // RMS error of the 4 ROI corners (truth: identity warp).
    const double ex = r.p[1];
    const double ey = r.p[2];
    const double er = r.p[0] * s.radius;
    const double rms = std::sqrt(ex * ex + ey * ey + 2.0 * er * er);
    if (std::isfinite(rms) && rms < 1.0) ++ok;
    for (int j = 0; j < 4; ++j) iters += r.iterations[j];
  }
  *mean_iters = iters / trials;
  return 100.0 * ok / trials;
}

// Baker & Matthews: perturb the true warp by Gaussian displacements (sigma
// px) and count the trials whose final RMS corner error is below 1 px.
// (a) the corners: centre dx, dy and half-width dr each N(0, sigma);
// (b) translation only (frame-to-frame motion, the case HMPMR targets).
void convergence(Tracker& t, int trials) {
  Frame f;
  Scene s;
  s.cx = 320.3;
  s.cy = 240.6;
  s.radius = 50;
  aarvis::tracker::test::render(s, f.view());
  std::printf("\n## Convergence frequency (%d trials per sigma, 100 px drogue, 640x480)\n\n",
              trials);
  std::printf(
      "| sigma (px) | (a) 1 level | (a) 3 levels, box | (a) 3 levels | (b) 1 level | "
      "(b) 3 levels, box | (b) 3 levels | "
      "(b) 3 levels mean iterations |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  const double sigmas[] = {1, 2, 4, 6, 8, 10, 12, 15, 20};
  for (const double sigma : sigmas) {
    double it = 0;
    double unused = 0;
    const double a1 = convergence_rate(t, f, s, 1, sigma, true, trials, &unused);
    const double a3box = convergence_rate(t, f, s, 3, sigma, true, trials, &unused, false);
    const double a3 = convergence_rate(t, f, s, 3, sigma, true, trials, &unused);
    const double b1 = convergence_rate(t, f, s, 1, sigma, false, trials, &unused);
    const double b3box = convergence_rate(t, f, s, 3, sigma, false, trials, &unused, false);
    const double b3 = convergence_rate(t, f, s, 3, sigma, false, trials, &it);
    std::printf("| %.0f | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f |\n",
                sigma, a1, a3box, a3, b1, b3box, b3, it);
  }
}

double thread_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

void timing(Tracker& t, double radius, const char* label, int frames, const TrackerConfig& cfg) {
  std::vector<Frame> seq(static_cast<std::size_t>(frames));
  Scene s;
  s.radius = radius;
  std::vector<Scene> truth;
  for (int k = 0; k < frames; ++k) {
    // Turbulence-like motion: a few px per frame, slow approach.
    s.cx = 320.0 + 40.0 * std::sin(0.05 * k) + 3.0 * std::sin(0.4 * k);
    s.cy = 240.0 + 25.0 * std::cos(0.035 * k) + 2.0 * std::sin(0.5 * k + 1.0);
    s.radius = radius * (1.0 + 0.0005 * k);
    aarvis::tracker::test::render(s, seq[static_cast<std::size_t>(k)].view());
    truth.push_back(s);
  }
  t.configure(cfg);
  t.init(seq[0].view(), box(truth[0]));
  std::vector<double> us;
  std::vector<double> cpu;
  std::vector<int> its;
  int lost = 0;
  double worst_err = 0;
  for (int k = 1; k < frames; ++k) {
    const double c0 = thread_us();
    const auto t0 = std::chrono::steady_clock::now();
    const TrackResult r = t.step(seq[static_cast<std::size_t>(k)].view());
    const auto t1 = std::chrono::steady_clock::now();
    cpu.push_back(thread_us() - c0);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    its.push_back(r.iterations[0] + r.iterations[1] + r.iterations[2] + r.iterations[3]);
    if (r.lost) {
      ++lost;
      t.init(seq[static_cast<std::size_t>(k)].view(), box(truth[static_cast<std::size_t>(k)]));
      continue;
    }
    const double ex = r.roi.x + 0.5 * r.roi.width - truth[static_cast<std::size_t>(k)].cx;
    const double ey = r.roi.y + 0.5 * r.roi.height - truth[static_cast<std::size_t>(k)].cy;
    worst_err = std::max(worst_err, std::hypot(ex, ey));
  }
  std::vector<double> sorted = us;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> csorted = cpu;
  std::sort(csorted.begin(), csorted.end());
  const auto pct = [](const std::vector<double>& v, double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  double mean_it = 0;
  int max_it = 0;
  for (int v : its) {
    mean_it += v;
    max_it = std::max(max_it, v);
  }
  mean_it /= static_cast<double>(its.size());
  std::printf("| %s | %d | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.1f / %d | %d | %.3f |\n",
              label, t.base_log2(), pct(sorted, 0.5), pct(sorted, 0.99), sorted.back(),
              pct(csorted, 0.5), pct(csorted, 0.99), csorted.back(), mean_it, max_it, lost,
              worst_err);
}
}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? static_cast<int>(std::strtol(argv[1], nullptr, 10)) : 200;
  const int frames = argc > 2 ? static_cast<int>(std::strtol(argv[2], nullptr, 10)) : 300;
  auto t = std::make_unique<Tracker>(TrackerConfig{});
  std::printf("# bench_tracker (sizeof(Tracker) = %zu bytes)\n", sizeof(Tracker));
  convergence(*t, trials);
  std::printf("\n## Per-frame time, 640x480, %d frames (step() only, one core)\n\n", frames - 1);
  std::printf(
      "| case | base level | wall median (us) | wall p99 | wall max | CPU median (us) | CPU p99 | "
      "CPU max | iterations mean / max | lost | worst centre error (px) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  TrackerConfig gb;
  TrackerConfig plain;
  plain.illumination = Illumination::None;
  TrackerConfig pre;
  pre.hessian_from_used_pixels = false;
  timing(*t, 50, "100 px, gain-bias (default)", frames, gb);
  timing(*t, 50, "100 px, plain", frames, plain);
  timing(*t, 50, "100 px, gain-bias, precomputed Hessian", frames, pre);
  timing(*t, 150, "300 px, gain-bias (default)", frames, gb);
  timing(*t, 150, "300 px, plain", frames, plain);
  return 0;
}
