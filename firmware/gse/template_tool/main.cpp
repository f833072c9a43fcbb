// aarvis-template: make and check the detector's reference template bank.
//
//   aarvis-template crop FRAME.pgm X Y W H OUT.pgm
//       Crops the drogue square (X, Y, W, H, full-resolution pixels) from a
//       recorded frame. The ROI must lie inside the frame, and W and H
//       between the detector's smallest and largest template (template_limits).
//   aarvis-template check DIR [FRAME_W FRAME_H]
//       Loads DIR like the firmware does and reports per template: size,
//       grey contrast, edge contrast, whether the detector accepts it, its
//       search levels; near-duplicate pairs; gaps in scale coverage; the NCC
//       work bound per frame. Exit status 1 if a template is refused or two
//       are near-duplicates.
//   aarvis-template detect FRAME.pgm DIR
//       Runs the detector with the bank on one frame and prints the result.
//   aarvis-template model DIR DIAMETER_M CENTRE_M [OUT.toml [OUT.png]]
//       Measures the drogue model (its concentric edges) from the bank,
//       prints it, writes the model file and a picture of the largest
//       template with the edges drawn (docs/drogue-model.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "aarvis/detector/detector.hpp"
#include "aarvis/imaging/downsample.hpp"
#include "aarvis/imaging/sobel.hpp"
#include "aarvis/io/pgm.hpp"
#include "aarvis/io/template_bank.hpp"
#include "model_command.hpp"

namespace {

using Frame = aarvis::imaging::FixedImage<std::uint8_t, aarvis::imaging::kMaxFrameWidth,
                                          aarvis::imaging::kMaxFrameHeight>;

int usage() {
  (void)std::fprintf(stderr,
                     "usage: aarvis-template crop FRAME.pgm X Y W H OUT.pgm\n"
                     "       aarvis-template check DIR [FRAME_W FRAME_H]\n"
                     "       aarvis-template detect FRAME.pgm DIR\n"
                     "       aarvis-template model DIR DIAMETER_M CENTRE_M [OUT.toml [OUT.png]]\n");
  return 2;
}

// The detector's template size limits (Detector::add_template), with why:
//  - at most detector::kMaxTemplateSide (512) px a side: the detector keeps
//    each template's half-resolution edge pyramid in fixed storage of
//    (512 / 2)^2 pixels per level 0 (the bank reader's 512x512 images match);
//  - at least 2 x coarse_min_side (12) px a side: the coarse search level
//    must keep coarse_min_side pixels at half resolution.
// (The tracker takes any ROI from 8 px up: its template is built at the
// pyramid level where the ROI fits 160 px, so it is not the limit.)
constexpr int kMaxSide = aarvis::detector::kMaxTemplateSide;
int min_side() { return 2 * aarvis::detector::DetectorConfig{}.coarse_min_side; }

// Why the detector refuses a template of this size, or nullptr if the size is
// fine (a refused template of a good size is flat).
const char* size_refusal(int w, int h, char* buf, std::size_t n) {
  const int c = aarvis::detector::DetectorConfig{}.coarse_min_side;
  if (w > kMaxSide || h > kMaxSide) {
    (void)std::snprintf(buf, n,
                        "%dx%d is larger than %d px a side (detector::kMaxTemplateSide: the "
                        "detector's fixed template storage)",
                        w, h, kMaxSide);
    return buf;
  }
  if (w < min_side() || h < min_side()) {
    (void)std::snprintf(buf, n,
                        "%dx%d is smaller than %d px a side (2 x coarse_min_side %d: the coarse "
                        "search level needs %d px at half resolution)",
                        w, h, min_side(), c, c);
    return buf;
  }
  return nullptr;
}

// Why Detector::add_template refused img.
std::string refusal(aarvis::imaging::ConstImageU8 img) {
  char why[200];
  const char* r = size_refusal(img.width(), img.height(), why, sizeof why);
  return r != nullptr ? r
                      : "flat (its edge image has too little contrast at the detector's search "
                        "levels)";
}

bool parse_int(const char* s, int& v) {
  char* end = nullptr;
  const long x = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || x < -100000 || x > 100000) return false;
  v = static_cast<int>(x);
  return true;
}

double mean_of(aarvis::imaging::ConstImageU8 img) {
  double s = 0.0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) s += img.at(x, y);
  return s / (static_cast<double>(img.width()) * img.height());
}

double stddev_of(aarvis::imaging::ConstImageU8 img) {
  const double m = mean_of(img);
  double s = 0.0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) s += (img.at(x, y) - m) * (img.at(x, y) - m);
  return std::sqrt(s / (static_cast<double>(img.width()) * img.height()));
}

// Zero-mean NCC of two templates after nearest-neighbour resampling of both
// to the smaller size.
double similarity(aarvis::imaging::ConstImageU8 a, aarvis::imaging::ConstImageU8 b) {
  const int w = std::min(a.width(), b.width());
  const int h = std::min(a.height(), b.height());
  std::vector<double> va;
  std::vector<double> vb;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      va.push_back(a.at(x * a.width() / w, y * a.height() / h));
      vb.push_back(b.at(x * b.width() / w, y * b.height() / h));
    }
  }
  const auto n = static_cast<double>(va.size());
  double ma = 0.0;
  double mb = 0.0;
  for (std::size_t i = 0; i < va.size(); ++i) {
    ma += va[i];
    mb += vb[i];
  }
  ma /= n;
  mb /= n;
  double sab = 0.0;
  double saa = 0.0;
  double sbb = 0.0;
  for (std::size_t i = 0; i < va.size(); ++i) {
    sab += (va[i] - ma) * (vb[i] - mb);
    saa += (va[i] - ma) * (va[i] - ma);
    sbb += (vb[i] - mb) * (vb[i] - mb);
  }
  if (saa <= 0.0 || sbb <= 0.0) return 0.0;
  return sab / std::sqrt(saa * sbb);
}

int crop(int argc, char** argv) {
  if (argc != 8) return usage();
  int x = 0;
  int y = 0;
  int w = 0;
  int h = 0;
  if (!parse_int(argv[3], x) || !parse_int(argv[4], y) || !parse_int(argv[5], w) ||
      !parse_int(argv[6], h)) {
    return usage();
  }
  auto frame = std::make_unique<Frame>();
  aarvis::io::ErrorText err;
  if (aarvis::io::read_pgm(argv[2], *frame, err) != aarvis::io::PgmStatus::Ok) {
    (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
    return 1;
  }
  const aarvis::imaging::Rect roi{x, y, w, h};
  const aarvis::imaging::Rect in = aarvis::imaging::intersect(roi, frame->view().bounds());
  if (roi.empty() || in.width != w || in.height != h) {
    (void)std::fprintf(stderr,
                       "aarvis-template: ROI %d %d %d %d is not inside the %dx%d frame %s\n", x, y,
                       w, h, frame->width(), frame->height(), argv[2]);
    return 1;
  }
  char why[200];
  if (size_refusal(w, h, why, sizeof why) != nullptr) {
    (void)std::fprintf(stderr, "aarvis-template: ROI %s: the detector would refuse it; not written\n",
                       why);
    return 1;
  }
  if (w != h)
    (void)std::fprintf(stderr, "aarvis-template: note: ROI is not square (%dx%d)\n", w, h);
  if (aarvis::io::write_pgm(argv[7], frame->view().sub(roi), err) != aarvis::io::PgmStatus::Ok) {
    (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
    return 1;
  }
  (void)std::printf("wrote %s: %dx%d from %s at (%d, %d)\n", argv[7], w, h, argv[2], x, y);
  return 0;
}

int check(int argc, char** argv) {
  if (argc != 3 && argc != 5) return usage();
  int fw = 640;
  int fh = 480;
  if (argc == 5) {
    // The detector takes even frame sizes up to its frame capacity.
    if (!parse_int(argv[3], fw) || !parse_int(argv[4], fh) || fw < 2 || fh < 2 ||
        fw > aarvis::imaging::kMaxFrameWidth || fh > aarvis::imaging::kMaxFrameHeight ||
        fw % 2 != 0 || fh % 2 != 0) {
      (void)std::fprintf(stderr,
                         "aarvis-template: check: frame size '%s' x '%s': FRAME_W FRAME_H must be "
                         "even integers, 2..%d x 2..%d (the detector's frame capacity)\n",
                         argv[3], argv[4], aarvis::imaging::kMaxFrameWidth,
                         aarvis::imaging::kMaxFrameHeight);
      return 2;
    }
  }
  auto bank = std::make_unique<aarvis::io::TemplateBank>();
  aarvis::io::ErrorText err;
  const aarvis::io::BankStatus s = aarvis::io::load_template_bank(argv[2], *bank, err);
  if (s != aarvis::io::BankStatus::Ok) {
    (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
    return 1;
  }
  const aarvis::detector::DetectorConfig config;
  auto det = std::make_unique<aarvis::detector::Detector>(config);
  int errors = 0;
  (void)std::printf("%-24s %9s %8s %8s %8s %-10s\n", "template", "size", "grey sd", "edge sd",
                    "levels", "status");
  std::vector<int> sides;
  for (int i = 0; i < bank->count(); ++i) {
    const auto img = bank->image(i);
    const double grey_sd = stddev_of(img);
    // Edge contrast of the half-resolution template, as the detector sees it.
    std::vector<std::uint8_t> half(static_cast<std::size_t>(img.width() / 2) * (img.height() / 2));
    std::vector<std::uint8_t> edge(half.size());
    double edge_sd = 0.0;
    if (!half.empty()) {
      aarvis::imaging::ImageU8 hv(half.data(), img.width() / 2, img.height() / 2);
      aarvis::imaging::ImageU8 ev(edge.data(), img.width() / 2, img.height() / 2);
      (void)aarvis::imaging::downsample_by_2(img, hv);
      (void)aarvis::imaging::sobel_magnitude(hv, ev);
      edge_sd = stddev_of(ev);
    }
    const bool accepted = det->add_template(img);
    std::string status = "ok";
    if (!accepted) status = "REFUSED: " + refusal(img);
    if (accepted && grey_sd < 15.0) status = "low-contrast";
    if (!accepted) ++errors;
    char levels[32] = "-";
    if (accepted) {
      const int k = det->template_count() - 1;
      (void)std::snprintf(levels, sizeof levels, "%d..%d", det->final_level(k),
                          det->coarse_level(k));
      sides.push_back(std::max(img.width(), img.height()));
    }
    (void)std::printf("%-24s %4dx%-4d %8.1f %8.1f %8s %-10s\n", bank->name(i), img.width(),
                      img.height(), grey_sd, edge_sd, levels, status.c_str());
  }
  // Near-duplicates: similar size and nearly the same picture.
  int dups = 0;
  for (int i = 0; i < bank->count(); ++i) {
    for (int j = i + 1; j < bank->count(); ++j) {
      const auto a = bank->image(i);
      const auto b = bank->image(j);
      const double ratio = static_cast<double>(std::max(a.width(), b.width())) /
                           std::max(1, std::min(a.width(), b.width()));
      if (ratio > 1.05) continue;
      const double sim = similarity(a, b);
      if (sim > 0.97) {
        (void)std::printf("near-duplicate: %s and %s (size ratio %.3f, NCC %.3f)\n", bank->name(i),
                          bank->name(j), ratio, sim);
        ++dups;
      }
    }
  }
  std::sort(sides.begin(), sides.end());
  for (std::size_t i = 1; i < sides.size(); ++i) {
    const double gap = static_cast<double>(sides[i]) / sides[i - 1];
    if (gap > 1.5) {
      (void)std::printf("scale gap: %d -> %d px (x%.2f): drogues in between rely on the fallback\n",
                        sides[i - 1], sides[i], gap);
    }
  }
  (void)std::printf(
      "%d templates, %d refused, %d near-duplicate pairs; NCC work bound at %dx%d: %lld "
      "multiply-adds per frame\n",
      bank->count(), errors, dups, fw, fh, static_cast<long long>(det->worst_case_macs(fw, fh)));
  return errors > 0 || dups > 0 ? 1 : 0;
}

int detect(int argc, char** argv) {
  if (argc != 4) return usage();
  auto frame = std::make_unique<Frame>();
  aarvis::io::ErrorText err;
  if (aarvis::io::read_pgm(argv[2], *frame, err) != aarvis::io::PgmStatus::Ok) {
    (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
    return 1;
  }
  auto bank = std::make_unique<aarvis::io::TemplateBank>();
  if (aarvis::io::load_template_bank(argv[3], *bank, err) != aarvis::io::BankStatus::Ok) {
    (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
    return 1;
  }
  auto det = std::make_unique<aarvis::detector::Detector>(aarvis::detector::DetectorConfig{});
  for (int i = 0; i < bank->count(); ++i) {
    if (!det->add_template(bank->image(i))) {
      (void)std::printf("refused: %s: %s\n", bank->name(i), refusal(bank->image(i)).c_str());
    }
  }
  const aarvis::detector::Detection d = det->detect(frame->view());
  (void)std::printf("found %s, method %s, ROI %d %d %d %d, centre (%.1f, %.1f) r %.1f%s\n",
                    d.found ? "yes" : "no", to_string(d.method), d.roi.x, d.roi.y, d.roi.width,
                    d.roi.height, static_cast<double>(d.centre_x), static_cast<double>(d.centre_y),
                    static_cast<double>(d.centre_radius), d.centre_occluded ? " (occluded)" : "");
  (void)std::printf("best NCC %.3f (template %d), TM: %s, fallback: %s\n",
                    static_cast<double>(d.best_score), d.best_template, to_string(d.tm_reason),
                    to_string(d.fallback_reason));
  return d.found ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string cmd = argv[1];
  if (cmd == "crop") return crop(argc, argv);
  if (cmd == "check") return check(argc, argv);
  if (cmd == "detect") return detect(argc, argv);
  if (cmd == "model") {
    const int rc = model_command(argc, argv);
    return rc < 0 ? usage() : rc;
  }
  return usage();
}
