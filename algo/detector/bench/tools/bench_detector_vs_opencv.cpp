// bench_detector_vs_opencv: our detector side by side with OpenCV's
// cv::matchTemplate on the same half-resolution edge images and the same K = 10
// edge templates, in one run. Prints figures; asserts nothing.
//
// OpenCV is a reference only: this host benchmark is the only code that links
// it (never algo/ or firmware/). Run on host-release:
//   build/<dir>/algo/detector/bench/bench_detector_vs_opencv [repetitions]
//
// Per input (640x480 frame): ours = one full Detector::detect() (2x2 mean,
// Sobel, blur, edge pyramid and integral images, coarse-to-fine NCC of the 10
// templates, dark-centre verification, fallback if needed). OpenCV = for each
// of the 10 templates, cv::matchTemplate of its edge image over the whole
// 320x240 edge image of that frame (exhaustive, the paper's method) and
// cv::minMaxLoc; the best template wins. The edge images are the detector's
// own (Detector::last_edges() of the frame; the templates' by the same
// pipeline, from a second Detector), so OpenCV is not charged for them: the
// time ratio favours OpenCV. Scores: TM_CCORR_NORMED (the paper's eq. 11) and
// TM_CCOEFF_NORMED (the zero-mean form our detector computes, so its scores
// are comparable with ours).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "aarvis/detector/detector.hpp"
#include "bank.hpp"
#include "synth.hpp"

namespace synth = aarvis::detector::synth;
using aarvis::detector::Detection;
using aarvis::detector::Detector;
using aarvis::detector::DetectorConfig;

namespace {
constexpr int kW = 640;
constexpr int kH = 480;
constexpr int kK = 10;
constexpr float kDMin = 30.0F;
constexpr float kDMax = 400.0F;

double thread_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

aarvis::imaging::FixedImage<std::uint8_t, kW, kH> g_frame;
Detector g_det{DetectorConfig{}};    // the detector under test, K = 10
Detector g_edger{DetectorConfig{}};  // no templates: edge images of the templates

struct Scene {
  float d = 0.0F;  // drogue diameter (0: no drogue)
  float x = 0.0F;
  float y = 0.0F;
  float gain = 1.0F;
  float noise = 3.0F;
  bool clutter = false;
};

void render(const Scene& s, aarvis::imaging::ImageU8 f) {
  synth::sky(f, 165, 205);
  if (s.clutter) synth::clutter(f, 99, 40);
  if (s.d > 0.0F) {
    synth::Drogue dr;
    dr.cx = s.x;
    dr.cy = s.y;
    dr.diameter = s.d;
    dr.gain = s.gain;
    synth::draw_drogue(f, dr);
  }
  if (s.noise > 0.0F) synth::noise(f, s.noise, 7);
}

struct CvResult {
  double score = -2.0;  // best over the templates
  int templ = -1;
  double cx = 0.0;  // centre of the best window, full-resolution pixel-centre coordinates
  double cy = 0.0;
  double scores[kK] = {};  // best per template
};

// Exhaustive OpenCV matching of every template over the edge image.
CvResult cv_match(const cv::Mat& edges, const std::vector<cv::Mat>& tpl, int method) {
  CvResult r;
  cv::Mat out;
  for (std::size_t k = 0; k < tpl.size(); ++k) {
    if (tpl[k].cols > edges.cols || tpl[k].rows > edges.rows) continue;
    cv::matchTemplate(edges, tpl[k], out, method);
    double mx = 0.0;
    cv::Point loc;
    cv::minMaxLoc(out, nullptr, &mx, nullptr, &loc);
    r.scores[k] = mx;
    if (mx > r.score) {
      r.score = mx;
      r.templ = static_cast<int>(k);
      // Half-resolution window centre -> full resolution (pixel centres):
      // half pixel i covers full pixels 2i, 2i + 1 (centre 2i + 0.5).
      r.cx = 2.0 * (loc.x + 0.5 * tpl[k].cols) - 0.5;
      r.cy = 2.0 * (loc.y + 0.5 * tpl[k].rows) - 0.5;
    }
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, static_cast<int>(std::strtol(argv[1], nullptr, 10))) : 20;
  cv::setNumThreads(1);
  (void)g_frame.resize(kW, kH);

  // The bank: K synthetic drogue templates, 30..400 px (as bench_detector),
  // and their half-resolution edge images by the detector's own pipeline.
  std::vector<cv::Mat> tpl;
  for (int i = 0; i < kK; ++i) {
    const float d = synth::bank_diameter(i, kK, kDMin, kDMax);
    const aarvis::imaging::ConstImageU8 g = synth::render_template(d, 0.2F * static_cast<float>(i));
    if (!g_det.add_template(g)) {
      std::printf("template %d refused\n", i);
      return 1;
    }
    (void)g_edger.detect(g);
    const aarvis::imaging::ConstImageU8 e = g_edger.last_edges();
    cv::Mat m(e.height(), e.width(), CV_8U);
    for (int y = 0; y < e.height(); ++y)
      std::copy(e.row(y), e.row(y) + e.width(), m.ptr<std::uint8_t>(y));
    tpl.push_back(m);
  }

  std::printf("# bench_detector_vs_opencv: OpenCV %s, cv::getNumThreads() = %d, optimized %s\n",
              CV_VERSION, cv::getNumThreads(), cv::useOptimized() ? "on" : "off");
  std::printf(
      "640x480 frames -> 320x240 edge images; K = %d templates (30..400 px); %d repetitions\n", kK,
      reps);
  for (int i = 0; i < kK; ++i) {
    std::printf("  template %d: %3.0f px drogue, edge image %dx%d\n", i,
                synth::bank_diameter(i, kK, kDMin, kDMax), tpl[static_cast<std::size_t>(i)].cols,
                tpl[static_cast<std::size_t>(i)].rows);
  }

  // Drogues at the bank's scales and between them, at several positions, a
  // dim and a cluttered one, and two drogue-free frames.
  const Scene scenes[] = {{40.0F, 300.0F, 200.0F},
                          {53.0F, 420.0F, 150.0F},
                          {60.0F, 200.0F, 300.0F},
                          {71.0F, 330.0F, 250.0F},
                          {95.0F, 250.0F, 200.0F},
                          {110.0F, 400.0F, 260.0F},
                          {126.0F, 320.0F, 240.0F},
                          {150.0F, 200.0F, 180.0F},
                          {169.0F, 300.0F, 260.0F},
                          {200.0F, 380.0F, 220.0F},
                          {225.0F, 320.0F, 240.0F},
                          {300.0F, 320.0F, 240.0F},
                          {95.0F, 330.0F, 250.0F, 0.7F},
                          {169.0F, 250.0F, 260.0F, 1.0F, 3.0F, true},
                          {0.0F, 0.0F, 0.0F, 1.0F, 3.0F, true},
                          {0.0F, 0.0F, 0.0F}};

  std::printf(
      "\n| input | ours ms (CPU median) | OpenCV CCORR_NORMED ms | ratio | OpenCV CCOEFF_NORMED "
      "ms | ratio | ours: found, template, score | CCORR: template, score | CCOEFF: template, "
      "score | centre error px: ours / CCORR / CCOEFF | mean abs score diff ours-CCOEFF |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---|---|---|---|---:|\n");
  std::vector<double> all_ours;
  std::vector<double> all_ccorr;
  std::vector<double> all_ccoeff;
  std::vector<double> ratio_ccorr;
  std::vector<double> ratio_ccoeff;
  int drogues = 0;
  int same_tpl_ccorr = 0;
  int same_tpl_ccoeff = 0;
  int near_ccorr = 0;  // OpenCV's best window centre within max(3 px, 6 % of D) of ours
  int near_ccoeff = 0;
  int truth_ours = 0;  // within max(3 px, 6 % of D) of the truth
  int truth_ccorr = 0;
  int truth_ccoeff = 0;
  for (const Scene& s : scenes) {
    render(s, g_frame.view());
    Detection d = g_det.detect(g_frame.view());  // warm-up
    const aarvis::imaging::ConstImageU8 e = g_det.last_edges();
    // The same edge image for OpenCV (a copy: the detector reuses its buffer).
    cv::Mat edges(e.height(), e.width(), CV_8U);
    for (int y = 0; y < e.height(); ++y)
      std::copy(e.row(y), e.row(y) + e.width(), edges.ptr<std::uint8_t>(y));
    CvResult ccorr = cv_match(edges, tpl, cv::TM_CCORR_NORMED);
    CvResult ccoeff = cv_match(edges, tpl, cv::TM_CCOEFF_NORMED);
    std::vector<double> t_ours;
    std::vector<double> t_ccorr;
    std::vector<double> t_ccoeff;
    // Interleaved repetitions, so machine load affects all three alike.
    for (int r = 0; r < reps; ++r) {
      double c0 = thread_ms();
      d = g_det.detect(g_frame.view());
      t_ours.push_back(thread_ms() - c0);
      c0 = thread_ms();
      ccorr = cv_match(edges, tpl, cv::TM_CCORR_NORMED);
      t_ccorr.push_back(thread_ms() - c0);
      c0 = thread_ms();
      ccoeff = cv_match(edges, tpl, cv::TM_CCOEFF_NORMED);
      t_ccoeff.push_back(thread_ms() - c0);
    }
    const double mo = median(t_ours);
    const double mr = median(t_ccorr);
    const double mf = median(t_ccoeff);
    all_ours.insert(all_ours.end(), t_ours.begin(), t_ours.end());
    all_ccorr.insert(all_ccorr.end(), t_ccorr.begin(), t_ccorr.end());
    all_ccoeff.insert(all_ccoeff.end(), t_ccoeff.begin(), t_ccoeff.end());
    ratio_ccorr.push_back(mr / mo);
    ratio_ccoeff.push_back(mf / mo);

    char label[64];
    if (s.d > 0.0F) {
      (void)std::snprintf(label, sizeof label, "drogue %.0f px at (%.0f, %.0f)%s%s",
                          static_cast<double>(s.d), static_cast<double>(s.x),
                          static_cast<double>(s.y), s.gain < 1.0F ? ", dim" : "",
                          s.clutter ? ", clutter" : "");
    } else {
      (void)std::snprintf(label, sizeof label, "no drogue%s", s.clutter ? ", clutter" : ", sky");
    }
    // Ours: the found ROI's centre (pixel-centre coordinates).
    const double ox = d.roi.x + 0.5 * d.roi.width - 0.5;
    const double oy = d.roi.y + 0.5 * d.roi.height - 0.5;
    double diff = 0.0;
    for (int k = 0; k < kK; ++k)
      diff += std::fabs(static_cast<double>(d.template_scores[k]) - ccoeff.scores[k]);
    diff /= kK;
    char err[96] = "-";
    if (s.d > 0.0F) {
      ++drogues;
      const double tol = std::max(3.0, 0.06 * static_cast<double>(s.d));
      const auto dist = [&s](double x, double y) {
        return std::hypot(x - static_cast<double>(s.x), y - static_cast<double>(s.y));
      };
      const double eo = d.found ? dist(ox, oy) : -1.0;
      const double er = dist(ccorr.cx, ccorr.cy);
      const double ef = dist(ccoeff.cx, ccoeff.cy);
      truth_ours += d.found && eo <= tol ? 1 : 0;
      truth_ccorr += er <= tol ? 1 : 0;
      truth_ccoeff += ef <= tol ? 1 : 0;
      if (d.found) {
        near_ccorr += std::hypot(ccorr.cx - ox, ccorr.cy - oy) <= tol ? 1 : 0;
        near_ccoeff += std::hypot(ccoeff.cx - ox, ccoeff.cy - oy) <= tol ? 1 : 0;
      }
      same_tpl_ccorr += d.best_template == ccorr.templ ? 1 : 0;
      same_tpl_ccoeff += d.best_template == ccoeff.templ ? 1 : 0;
      if (d.found) {
        (void)std::snprintf(err, sizeof err, "%.1f / %.1f / %.1f", eo, er, ef);
      } else {
        (void)std::snprintf(err, sizeof err, "not found / %.1f / %.1f", er, ef);
      }
    }
    std::printf(
        "| %s | %.3f | %.3f | %.1f | %.3f | %.1f | %s %s, %d, %.3f | %d, %.3f | %d, %.3f | %s | "
        "%.3f |\n",
        label, mo, mr, mr / mo, mf, mf / mo, d.found ? "yes" : "no",
        d.found ? to_string(d.method) : "", d.best_template, static_cast<double>(d.best_score),
        ccorr.templ, ccorr.score, ccoeff.templ, ccoeff.score, err, diff);
  }
  std::printf(
      "\nAll inputs (%zu detections each): CPU median ours %.3f ms (p99 %.3f), "
      "OpenCV CCORR_NORMED %.3f ms (p99 %.3f), CCOEFF_NORMED %.3f ms (p99 %.3f)\n",
      all_ours.size(), median(all_ours), quantile(all_ours, 0.99), median(all_ccorr),
      quantile(all_ccorr, 0.99), median(all_ccoeff), quantile(all_ccoeff, 0.99));
  std::printf(
      "Median of per-input time ratios (OpenCV / ours): CCORR_NORMED %.1f, CCOEFF_NORMED %.1f\n",
      median(ratio_ccorr), median(ratio_ccoeff));
  std::printf(
      "Drogue inputs: %d. Best window within max(3 px, 6 %% of D) of the truth: ours %d, CCORR %d, "
      "CCOEFF %d; OpenCV's best within that of ours: CCORR %d, CCOEFF %d; same best template as "
      "ours: CCORR %d, CCOEFF %d\n",
      drogues, truth_ours, truth_ccorr, truth_ccoeff, near_ccorr, near_ccoeff, same_tpl_ccorr,
      same_tpl_ccoeff);
  return 0;
}
