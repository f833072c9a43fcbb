// bench_tracker_vs_opencv: HMPMR-ICIA (aarvis::tracker) side by side with
// OpenCV's cv::findTransformECC on the same synthetic frames, template, ROI
// and start points, in one run. Prints figures; asserts nothing.
//
// OpenCV is a reference only: this host benchmark is the only code that
// links it (never algo/ or firmware/). Run on host-release:
//   build/<dir>/algo/tracker/bench/bench_tracker_vs_opencv [frames] [rounds] [trials]
//
// Both methods get, per sequence: the same 640x480 8-bit frames; the same
// integer ROI of frame 0 as the template (ours crops it and builds its mask M
// and pyramid; ECC gets the crop as its template image); per frame the start
// warp is the method's own result of the previous frame; the same iteration
// cap (100, per level for ours) and epsilon (1e-5: ours on ||dp||, ECC on the
// change of the correlation coefficient, its only criterion); one thread
// (cv::setNumThreads(1)). ECC is given the same search region as ours (the
// predicted ROI +- 0.5 x its side + 16 px): the frame outside it is not
// passed, so its per-call blur and gradients are not paid over the whole frame.
// Error: RMS distance of the 4 template-ROI corners mapped by the estimated
// warp and by the true motion (frame 0 -> frame k), frame pixels.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/video/tracking.hpp>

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
constexpr int kMaxIterations = 100;
constexpr double kEps = 1e-5;

double thread_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

// A 2D similarity-or-affine warp in frame pixel-corner coordinates:
// x' = A x + b. Both methods' results are converted to it.
struct Affine {
  double a[4] = {1, 0, 0, 1};
  double b[2] = {0, 0};
  void apply(double x, double y, double* ox, double* oy) const {
    *ox = a[0] * x + a[1] * y + b[0];
    *oy = a[2] * x + a[3] * y + b[1];
  }
};

// The template: an integer ROI of frame 0 (frame pixel-corner coordinates).
struct Roi {
  int x = 0;
  int y = 0;
  int side = 0;
};

// RMS distance of the ROI's 4 corners under two warps.
double corner_rms(const Roi& r, const Affine& est, const Affine& truth) {
  const double xs[2] = {static_cast<double>(r.x), static_cast<double>(r.x + r.side)};
  const double ys[2] = {static_cast<double>(r.y), static_cast<double>(r.y + r.side)};
  double s = 0;
  for (const double x : xs) {
    for (const double y : ys) {
      double ex = 0;
      double ey = 0;
      double tx = 0;
      double ty = 0;
      est.apply(x, y, &ex, &ey);
      truth.apply(x, y, &tx, &ty);
      s += (ex - tx) * (ex - tx) + (ey - ty) * (ey - ty);
    }
  }
  const double rms = std::sqrt(s / 4.0);
  return std::isfinite(rms) ? rms : 1e9;
}

// True motion frame 0 -> frame k of the rendered drogue (centre c, radius r).
Affine true_warp(const Scene& s0, const Scene& sk) {
  const double sc = sk.radius / s0.radius;
  Affine w;
  w.a[0] = w.a[3] = sc;
  w.b[0] = sk.cx - sc * s0.cx;
  w.b[1] = sk.cy - sc * s0.cy;
  return w;
}

// Ours: x' = (1 + p1)(x - c0) + c0 + (p2, p3), c0 the ROI centre.
Affine from_ours(const Roi& r, const float p[3]) {
  const double c0x = r.x + 0.5 * r.side;
  const double c0y = r.y + 0.5 * r.side;
  const double sc = 1.0 + static_cast<double>(p[0]);
  Affine w;
  w.a[0] = w.a[3] = sc;
  w.b[0] = c0x - sc * c0x + static_cast<double>(p[1]);
  w.b[1] = c0y - sc * c0y + static_cast<double>(p[2]);
  return w;
}

// OpenCV: warp M (2x3) maps template pixel-centre coordinates u to input
// pixel-centre coordinates; the input is the frame region starting at (gx, gy).
// Frame corner coordinate x = u + roi + 0.5, so x' = A (x - roi - 0.5) + b + g + 0.5.
Affine from_cv(const Roi& r, const cv::Mat& m, int gx, int gy) {
  Affine w;
  w.a[0] = static_cast<double>(m.at<float>(0, 0));
  w.a[1] = static_cast<double>(m.at<float>(0, 1));
  w.a[2] = static_cast<double>(m.at<float>(1, 0));
  w.a[3] = static_cast<double>(m.at<float>(1, 1));
  const double ox = r.x + 0.5;
  const double oy = r.y + 0.5;
  w.b[0] = static_cast<double>(m.at<float>(0, 2)) + gx + 0.5 - (w.a[0] * ox + w.a[1] * oy);
  w.b[1] = static_cast<double>(m.at<float>(1, 2)) + gy + 0.5 - (w.a[2] * ox + w.a[3] * oy);
  return w;
}

// The inverse of from_cv: the 2x3 matrix for the region at (gx, gy).
cv::Mat to_cv(const Roi& r, const Affine& w, int gx, int gy) {
  cv::Mat m(2, 3, CV_32F);
  const double ox = r.x + 0.5;
  const double oy = r.y + 0.5;
  m.at<float>(0, 0) = static_cast<float>(w.a[0]);
  m.at<float>(0, 1) = static_cast<float>(w.a[1]);
  m.at<float>(1, 0) = static_cast<float>(w.a[2]);
  m.at<float>(1, 1) = static_cast<float>(w.a[3]);
  m.at<float>(0, 2) = static_cast<float>(w.a[0] * ox + w.a[1] * oy + w.b[0] - gx - 0.5);
  m.at<float>(1, 2) = static_cast<float>(w.a[2] * ox + w.a[3] * oy + w.b[1] - gy - 0.5);
  return m;
}

Roi roi_of(const Scene& s) {
  Roi r;
  r.side = static_cast<int>(std::lround(2.0 * s.radius));
  r.x = static_cast<int>(std::lround(s.cx - 0.5 * r.side));
  r.y = static_cast<int>(std::lround(s.cy - 0.5 * r.side));
  return r;
}

struct Frame {
  cv::Mat px = cv::Mat(kH, kW, CV_8U);
  aarvis::imaging::ImageU8 view() {
    return aarvis::imaging::ImageU8(px.ptr<std::uint8_t>(0), kW, kH,
                                    static_cast<std::ptrdiff_t>(px.step[0]));
  }
};

struct Sequence {
  const char* name = nullptr;
  std::vector<Frame> frames;
  std::vector<Scene> truth;
};

// Turbulence-like motion, as bench_tracker: a few px per frame; with
// `approach`, the drogue also grows 0.05 % per frame (15 % over 300 frames).
Sequence make_sequence(const char* name, double radius, int frames, bool approach) {
  Sequence q;
  q.name = name;
  q.frames.resize(static_cast<std::size_t>(frames));
  for (int k = 0; k < frames; ++k) {
    Scene s;
    s.cx = 320.0 + 40.0 * std::sin(0.05 * k) + 3.0 * std::sin(0.4 * k);
    s.cy = 240.0 + 25.0 * std::cos(0.035 * k) + 2.0 * std::sin(0.5 * k + 1.0);
    s.radius = radius * (approach ? 1.0 + 0.0005 * k : 1.0);
    aarvis::tracker::test::render(s, q.frames[static_cast<std::size_t>(k)].view());
    q.truth.push_back(s);
  }
  // Frame 0's drogue sits on integer ROI corners (template = ROI exactly).
  return q;
}

enum class Method { Ours, OursPlain, EccTranslation, EccAffine };
const char* method_name(Method m) {
  switch (m) {
    case Method::Ours:
      return "HMPMR-ICIA (ours, default: 3 levels, gain-bias)";
    case Method::OursPlain:
      return "HMPMR-ICIA (ours, plain: the paper's model)";
    case Method::EccTranslation:
      return "cv::findTransformECC MOTION_TRANSLATION";
    case Method::EccAffine:
      return "cv::findTransformECC MOTION_AFFINE";
  }
  return "?";
}
bool is_ecc(Method m) { return m == Method::EccTranslation || m == Method::EccAffine; }

TrackerConfig ours_config(Method m) {
  TrackerConfig c;
  c.max_iterations = kMaxIterations;
  c.eps = static_cast<float>(kEps);
  if (m == Method::OursPlain) c.illumination = Illumination::None;
  return c;
}

// The ECC search region around the current estimate of the template ROI.
cv::Rect region_for(const Roi& r, const Affine& w) {
  double x0 = 1e9;
  double y0 = 1e9;
  double x1 = -1e9;
  double y1 = -1e9;
  for (int i = 0; i < 4; ++i) {
    const double x = r.x + ((i & 1) != 0 ? r.side : 0);
    const double y = r.y + ((i & 2) != 0 ? r.side : 0);
    double ox = 0;
    double oy = 0;
    w.apply(x, y, &ox, &oy);
    x0 = std::min(x0, ox);
    y0 = std::min(y0, oy);
    x1 = std::max(x1, ox);
    y1 = std::max(y1, oy);
  }
  const double margin = 0.5 * std::max(x1 - x0, y1 - y0) + 16.0;
  const int gx0 = std::clamp(static_cast<int>(std::floor(x0 - margin)), 0, kW - 1);
  const int gy0 = std::clamp(static_cast<int>(std::floor(y0 - margin)), 0, kH - 1);
  const int gx1 = std::clamp(static_cast<int>(std::ceil(x1 + margin)), gx0 + 1, kW);
  const int gy1 = std::clamp(static_cast<int>(std::ceil(y1 + margin)), gy0 + 1, kH);
  return {gx0, gy0, gx1 - gx0, gy1 - gy0};
}

// One ECC alignment from start warp `w` (frame coordinates); false if OpenCV
// reported a failure (it throws cv::Exception when the iteration diverges).
bool ecc_align(const cv::Mat& tpl, const Roi& r, Frame& f, Method m, Affine* w) {
  const cv::Rect g = region_for(r, *w);
  cv::Mat warp = to_cv(r, *w, g.x, g.y);
  const int motion = m == Method::EccTranslation ? cv::MOTION_TRANSLATION : cv::MOTION_AFFINE;
  try {
    (void)cv::findTransformECC(
        tpl, f.px(g), warp, motion,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, kMaxIterations, kEps),
        cv::noArray(), 5);
  } catch (const cv::Exception&) {
    return false;
  }
  *w = from_cv(r, warp, g.x, g.y);
  return true;
}

struct Stats {
  std::vector<double> cpu;      // per frame: minimum thread CPU time over the rounds (us)
  std::vector<double> wall;     // every call of every round (us)
  std::vector<double> error;    // per frame, first round: corner RMS error (px)
  int failures = 0;             // ours: L = 1; ECC: an exception (restarted from the truth)
  std::vector<int> iterations;  // ours only (ECC does not report them)
};

// One round over the sequence with one method.
void run_round(Sequence& q, Method m, Tracker& t, Stats& st, bool first) {
  const Roi r = roi_of(q.truth[0]);
  const int n = static_cast<int>(q.frames.size());
  if (first) st.cpu.assign(static_cast<std::size_t>(n - 1), 1e30);
  cv::Mat tpl = q.frames[0].px(cv::Rect(r.x, r.y, r.side, r.side)).clone();
  Affine w;  // identity: the template in frame 0
  if (!is_ecc(m)) {
    t.configure(ours_config(m));
    (void)t.init(q.frames[0].view(), RoiF{static_cast<float>(r.x), static_cast<float>(r.y),
                                          static_cast<float>(r.side), static_cast<float>(r.side)});
  }
  for (int k = 1; k < n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const Affine truth = true_warp(q.truth[0], q.truth[ks]);
    bool ok = true;
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = thread_us();
    TrackResult res;
    if (is_ecc(m)) {
      ok = ecc_align(tpl, r, q.frames[ks], m, &w);
    } else {
      res = t.step(q.frames[ks].view());
      ok = !res.lost;
    }
    const double c = thread_us() - c0;
    const auto w1 = std::chrono::steady_clock::now();
    st.cpu[ks - 1] = std::min(st.cpu[ks - 1], c);
    st.wall.push_back(std::chrono::duration<double, std::micro>(w1 - w0).count());
    if (!is_ecc(m) && ok) w = from_ours(r, res.p);
    if (first) {
      st.error.push_back(ok ? corner_rms(r, w, truth) : 1e9);
      if (!ok) ++st.failures;
      if (!is_ecc(m)) {
        st.iterations.push_back(res.iterations[0] + res.iterations[1] + res.iterations[2] +
                                res.iterations[3]);
      }
    }
    if (!ok) {  // restart from the true motion, same template
      w = truth;
      if (!is_ecc(m)) {
        (void)t.init(q.frames[0].view(),
                     RoiF{static_cast<float>(r.x), static_cast<float>(r.y),
                          static_cast<float>(r.side), static_cast<float>(r.side)});
        t.set_warp(static_cast<float>(truth.a[0] - 1.0),
                   static_cast<float>(truth.b[0] - (1.0 - truth.a[0]) * (r.x + 0.5 * r.side)),
                   static_cast<float>(truth.b[1] - (1.0 - truth.a[0]) * (r.y + 0.5 * r.side)));
      }
    }
  }
}

double pct(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void sequences(int frames, int rounds) {
  std::vector<Sequence> seqs;
  seqs.push_back(make_sequence("100 px, translation only", 50, frames, false));
  seqs.push_back(make_sequence("100 px, translation + approach (scale +15 %)", 50, frames, true));
  seqs.push_back(make_sequence("300 px, translation + approach (scale +15 %)", 150, frames, true));
  const Method methods[] = {Method::Ours, Method::OursPlain, Method::EccTranslation,
                            Method::EccAffine};
  auto t = std::make_unique<Tracker>(TrackerConfig{});
  std::printf(
      "\n## Tracking sequences, 640x480, %d frames x %d rounds (per-frame call only, one "
      "thread)\n\n",
      frames - 1, rounds);
  std::printf(
      "| sequence | method | CPU median (us) | CPU p99 | CPU max | wall median | time ratio "
      "(median / ours) | error median (px) | error p99 | error max | frames > 1 px | failures "
      "| ours: iterations mean |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (Sequence& q : seqs) {
    Stats st[4];
    // Rounds interleave the methods, so machine load affects them alike.
    for (int round = 0; round < rounds; ++round)
      for (int i = 0; i < 4; ++i) run_round(q, methods[i], *t, st[i], round == 0);
    const double ours_med = pct(st[0].cpu, 0.5);
    for (int i = 0; i < 4; ++i) {
      const Stats& s = st[i];
      const auto over =
          std::count_if(s.error.begin(), s.error.end(), [](double e) { return e > 1.0; });
      const double it = std::accumulate(s.iterations.begin(), s.iterations.end(), 0.0);
      char its[32] = "-";
      if (!s.iterations.empty())
        (void)std::snprintf(its, sizeof its, "%.1f", it / static_cast<double>(s.iterations.size()));
      const double emax = pct(s.error, 1.0);
      char emax_s[32];
      if (emax >= 1e8) {
        (void)std::snprintf(emax_s, sizeof emax_s, "failed");
      } else {
        (void)std::snprintf(emax_s, sizeof emax_s, "%.3f", emax);
      }
      std::printf(
          "| %s | %s | %.0f | %.0f | %.0f | %.0f | %.2f | %.4f | %.3f | %s | %ld | %d | %s |\n",
          q.name, method_name(methods[i]), pct(s.cpu, 0.5), pct(s.cpu, 0.99), pct(s.cpu, 1.0),
          pct(s.wall, 0.5), pct(s.cpu, 0.5) / ours_med, pct(s.error, 0.5), pct(s.error, 0.99),
          emax_s, static_cast<long>(over), s.failures, its);
    }
  }
}

// Baker & Matthews protocol on one frame (truth: identity): the start warp is
// perturbed by N(0, sigma) on the centre (and, with `scale`, on the
// half-width); success if the final corner RMS error is below 1 px.
void convergence(int trials) {
  Scene s;
  s.cx = 320.0;
  s.cy = 240.0;
  s.radius = 50;
  Frame f;
  aarvis::tracker::test::render(s, f.view());
  const Roi r = roi_of(s);
  const cv::Mat tpl = f.px(cv::Rect(r.x, r.y, r.side, r.side)).clone();
  auto t = std::make_unique<Tracker>(TrackerConfig{});
  std::printf(
      "\n## Success rate (Baker & Matthews protocol), 100 px drogue, %d trials per sigma, same "
      "start points for every method\n\n",
      trials);
  std::printf(
      "| sigma (px) | (b) ours | (b) ECC translation | (b) ECC affine | (a) ours | (a) ECC "
      "affine | ours CPU median (us) | ECC translation | ECC affine |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  const double sigmas[] = {1, 2, 4, 6, 8, 10, 12, 15, 20};
  const Affine identity;
  for (const double sigma : sigmas) {
    int ok[5] = {};
    std::vector<double> cpu[3];
    for (int pass = 0; pass < 2; ++pass) {
      const bool scale = pass == 1;
      std::mt19937 rng(1234u + static_cast<unsigned>(sigma * 10));
      std::normal_distribution<double> n(0.0, sigma);
      for (int k = 0; k < trials; ++k) {
        const double dx = n(rng);
        const double dy = n(rng);
        const double dr = scale ? n(rng) : 0.0;
        const double sc = 1.0 + dr / (0.5 * r.side);
        // Start warp: scale sc about the ROI centre, then the shift.
        Affine start;
        start.a[0] = start.a[3] = sc;
        start.b[0] = (1.0 - sc) * (r.x + 0.5 * r.side) + dx;
        start.b[1] = (1.0 - sc) * (r.y + 0.5 * r.side) + dy;
        // Ours (the tracker's default configuration, no loss criteria: the
        // start is far from the previous ROI by construction).
        TrackerConfig c = ours_config(Method::Ours);
        c.thr_mae = 1e9f;
        c.thr_jump_px = 1e9f;
        c.thr_jump_width_px = 1e9f;
        c.thr_in_image = 0.0f;
        t->configure(c);
        (void)t->init(f.view(), RoiF{static_cast<float>(r.x), static_cast<float>(r.y),
                                     static_cast<float>(r.side), static_cast<float>(r.side)});
        t->set_warp(static_cast<float>(sc - 1.0), static_cast<float>(dx), static_cast<float>(dy));
        double c0 = thread_us();
        const TrackResult res = t->step(f.view());
        if (!scale) cpu[0].push_back(thread_us() - c0);
        if (!res.lost && corner_rms(r, from_ours(r, res.p), identity) < 1.0) ++ok[scale ? 3 : 0];
        // ECC translation: (b) only (it cannot represent a scale error).
        if (!scale) {
          Affine w = start;
          c0 = thread_us();
          const bool e = ecc_align(tpl, r, f, Method::EccTranslation, &w);
          cpu[1].push_back(thread_us() - c0);
          if (e && corner_rms(r, w, identity) < 1.0) ++ok[1];
        }
        Affine w = start;
        c0 = thread_us();
        const bool e = ecc_align(tpl, r, f, Method::EccAffine, &w);
        if (!scale) cpu[2].push_back(thread_us() - c0);
        if (e && corner_rms(r, w, identity) < 1.0) ++ok[scale ? 4 : 2];
      }
    }
    const auto rate = [trials](int v) { return 100.0 * v / trials; };
    std::printf("| %.0f | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.0f | %.0f | %.0f |\n",
                sigma, rate(ok[0]), rate(ok[1]), rate(ok[2]), rate(ok[3]), rate(ok[4]),
                pct(cpu[0], 0.5), pct(cpu[1], 0.5), pct(cpu[2], 0.5));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? static_cast<int>(std::strtol(argv[1], nullptr, 10)) : 300;
  const int rounds = argc > 2 ? static_cast<int>(std::strtol(argv[2], nullptr, 10)) : 3;
  const int trials = argc > 3 ? static_cast<int>(std::strtol(argv[3], nullptr, 10)) : 100;
  cv::setNumThreads(1);
  std::printf("# bench_tracker_vs_opencv: OpenCV %s, cv::getNumThreads() = %d, optimized %s\n",
              CV_VERSION, cv::getNumThreads(), cv::useOptimized() ? "on" : "off");
  std::printf(
      "same template (integer ROI of frame 0), same ROI, iteration cap %d, epsilon %g, "
      "ECC gaussFiltSize 5, no input mask\n",
      kMaxIterations, kEps);
  sequences(std::max(frames, 2), std::max(rounds, 1));
  convergence(std::max(trials, 1));
  return 0;
}
