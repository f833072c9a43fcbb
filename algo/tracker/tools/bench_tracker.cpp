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

struct Sequence {
  std::vector<Frame> frames;
  std::vector<Scene> truth;
};

Sequence make_sequence(double radius, int frames, bool noise_after_first) {
  Sequence q;
  q.frames.resize(static_cast<std::size_t>(frames));
  Scene s;
  s.radius = radius;
  for (int k = 0; k < frames; ++k) {
    // Turbulence-like motion: a few px per frame, slow approach.
    s.cx = 320.0 + 40.0 * std::sin(0.05 * k) + 3.0 * std::sin(0.4 * k);
    s.cy = 240.0 + 25.0 * std::cos(0.035 * k) + 2.0 * std::sin(0.5 * k + 1.0);
    s.radius = radius * (1.0 + 0.0005 * k);
    Scene r = s;
    if (noise_after_first && k > 0) {  // pathological: pure noise frames
      r.gain = 0.0;
      r.offset = 128;
      r.noise = 127;
      r.seed = static_cast<std::uint32_t>(k);
    }
    aarvis::tracker::test::render(r, q.frames[static_cast<std::size_t>(k)].view());
    q.truth.push_back(s);
  }
  return q;
}

struct Stats {
  std::vector<double> wall_all;  // every step of every round
  std::vector<double> best_cpu;  // per frame, the minimum CPU time over the rounds
  std::vector<int> its;
  int lost = 0;
  double worst_err = 0;
  int base = 0;
};

// One round over the sequence; the first round also records iterations and errors.
void run_round(Tracker& t, Sequence& q, const TrackerConfig& cfg, Stats& st, bool first) {
  t.configure(cfg);
  t.init(q.frames[0].view(), box(q.truth[0]));
  st.base = t.base_log2();
  const int n = static_cast<int>(q.frames.size());
  if (first) st.best_cpu.assign(static_cast<std::size_t>(n - 1), 1e30);
  for (int k = 1; k < n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const double c0 = thread_us();
    const auto t0 = std::chrono::steady_clock::now();
    const TrackResult r = t.step(q.frames[ks].view());
    const auto t1 = std::chrono::steady_clock::now();
    const double c = thread_us() - c0;
    st.best_cpu[ks - 1] = std::min(st.best_cpu[ks - 1], c);
    st.wall_all.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (first) {
      st.its.push_back(r.iterations[0] + r.iterations[1] + r.iterations[2] + r.iterations[3]);
      if (!r.lost) {
        const double ex = r.roi.x + 0.5 * r.roi.width - q.truth[ks].cx;
        const double ey = r.roi.y + 0.5 * r.roi.height - q.truth[ks].cy;
        st.worst_err = std::max(st.worst_err, std::hypot(ex, ey));
      } else {
        ++st.lost;
      }
    }
    if (r.lost) t.init(q.frames[ks].view(), box(q.truth[ks]));
  }
}

void print(const char* label, Stats& st) {
  std::sort(st.wall_all.begin(), st.wall_all.end());
  std::sort(st.best_cpu.begin(), st.best_cpu.end());
  const auto pct = [](const std::vector<double>& v, double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  double mean_it = 0;
  int max_it = 0;
  for (int v : st.its) {
    mean_it += v;
    max_it = std::max(max_it, v);
  }
  mean_it /= static_cast<double>(st.its.size());
  std::printf("| %s | %d | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.1f / %d | %d | %.3f |\n",
              label, st.base, pct(st.best_cpu, 0.5), pct(st.best_cpu, 0.99), st.best_cpu.back(),
              pct(st.wall_all, 0.5), pct(st.wall_all, 0.99), st.wall_all.back(), mean_it, max_it,
              st.lost, st.worst_err);
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? static_cast<int>(std::strtol(argv[1], nullptr, 10)) : 200;
  const int frames = argc > 2 ? static_cast<int>(std::strtol(argv[2], nullptr, 10)) : 300;
  auto t = std::make_unique<Tracker>(TrackerConfig{});
  std::printf("# bench_tracker (sizeof(Tracker) = %zu bytes)\n", sizeof(Tracker));
  convergence(*t, trials);
  const int rounds = argc > 3 ? static_cast<int>(std::strtol(argv[3], nullptr, 10)) : 5;
  std::printf("\n## Per-frame time, 640x480, %d frames x %d rounds (step() only, one thread)\n\n",
              frames - 1, rounds);
  std::printf(
      "| case | base level | CPU median (us) | CPU p99 | CPU max | wall median (us) | wall p99 | "
      "wall max | iterations mean / max | lost | worst centre error (px) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  TrackerConfig gb;
  TrackerConfig plain;
  plain.illumination = Illumination::None;
  TrackerConfig pre;
  pre.hessian_from_used_pixels = false;
  TrackerConfig box_pyr;
  box_pyr.smooth_pyramid = false;
  TrackerConfig worst = no_alarms(TrackerConfig{});
  worst.eps = 0.0f;
  worst.mae_patience = 100;
  worst.constant_velocity = false;  // restart every frame from the same warp: all 300 iterations
  Sequence s100 = make_sequence(50, frames, false);
  Sequence s300 = make_sequence(150, frames, false);
  Sequence sworst = make_sequence(80, std::min(frames, 40), true);
  struct Case {
    const char* label = nullptr;
    Sequence* seq = nullptr;
    const TrackerConfig* cfg = nullptr;
    Stats st;
  };
  Case cases[] = {
      {"100 px, gain-bias (default)", &s100, &gb, {}},
      {"100 px, plain (paper)", &s100, &plain, {}},
      {"100 px, gain-bias, precomputed Hessian", &s100, &pre, {}},
      {"100 px, gain-bias, box pyramid", &s100, &box_pyr, {}},
      {"300 px, gain-bias (default)", &s300, &gb, {}},
      {"300 px, plain (paper)", &s300, &plain, {}},
      {"worst case: 160 px template, noise frames, 3 x 100 iterations", &sworst, &worst, {}}};
  // Rounds interleave the cases, so machine load affects them alike.
  for (int round = 0; round < rounds; ++round)
    for (Case& c : cases) run_round(*t, *c.seq, *c.cfg, c.st, round == 0);
  for (Case& c : cases) print(c.label, c.st);
  return 0;
}
