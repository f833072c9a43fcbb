#include "aarvis/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

#include "aarvis/calibration/calibration.hpp"

namespace aarvis::sim {
namespace {

struct Speed {
  const char* suffix;
  double mps;
};
constexpr Speed kSpeeds[] = {{"400", 0.4}, {"1000", 1.0}, {"2000", 2.0}};
constexpr const char* kAxes[] = {"x", "y", "z"};
constexpr int kWaves[] = {5, 10, 20};

// Exposure steps and ramps placed at fractions of the scenario's length.
ExposureProfile default_exposure(const std::string& name, double length_s) {
  const double l = length_s;
  if (name == "light" || name == "calm") {
    return ExposureProfile({{0.35 * l, 1.0}, {0.45 * l, 0.8}, {0.70 * l, 0.8}, {0.75 * l, 1.0}});
  }
  if (name == "moderate") {
    return ExposureProfile({{0.15 * l, 1.0}, {0.15 * l, 1.22}, {0.55 * l, 1.22}, {0.65 * l, 0.85}});
  }
  if (name.rfind("wave", 0) == 0) return ExposureProfile{};
  // Straight moves and spiral: a step down, then a ramp back up.
  return ExposureProfile({{0.33 * l, 1.0}, {0.33 * l, 0.82}, {0.6 * l, 0.82}, {0.8 * l, 1.0}});
}

}  // namespace

std::vector<ScenarioInfo> scenario_list() {
  std::vector<ScenarioInfo> list = {
      {"light", ApproachConfig::light(1).description},
      {"moderate", ApproachConfig::moderate(1).description},
      {"calm", ApproachConfig::calm(1).description},
  };
  for (const char* axis : kAxes) {
    for (const Speed& s : kSpeeds) {
      char desc[160];
      (void)std::snprintf(desc, sizeof desc,
                          "straight move along probe %c at %s mm/s (paper Test 2)",
                          static_cast<char>(axis[0] - 'a' + 'A'), s.suffix);
      list.push_back({std::string(axis) + "-" + s.suffix, desc});
    }
  }
  std::transform(std::begin(kWaves), std::end(kWaves), std::back_inserter(list), [](int a) {
    return ScenarioInfo{
        "wave-" + std::to_string(a),
        "vertical wave with drogue pitch +-" + std::to_string(a) + " deg at 4 m (paper Test 2)"};
  });
  list.push_back(
      {"spiral",
       "spiral of the probe during a 6 m -> 2 m approach; the probe hides up to 91 % of the "
       "drogue"});
  return list;
}

std::unique_ptr<Scenario> Scenario::make(const std::string& name, const Options& options) {
  if (!(options.rate_hz > 0.0) || options.rate_hz > 1000.0) {
    throw std::invalid_argument("rate must be in (0, 1000] Hz");
  }
  if (options.width < 64 || options.height < 48 || options.width > imaging::kMaxFrameWidth ||
      options.height > imaging::kMaxFrameHeight) {
    throw std::invalid_argument("image size must be between 64x48 and 1280x1024");
  }
  if (options.duration_s < 0.0 || options.duration_s > 3600.0) {
    throw std::invalid_argument("duration must be in [0, 3600] s");
  }
  if (!(options.noise_scale >= 0.0) || options.noise_scale > 10.0) {
    throw std::invalid_argument("noise scale must be in [0, 10]");
  }
  if (!(options.exposure_scale > 0.0) || options.exposure_scale > 4.0) {
    throw std::invalid_argument("exposure scale must be in (0, 4]");
  }
  if (!(options.k1 >= -0.4 && options.k1 <= 0.1)) {
    char buf[96];
    (void)std::snprintf(buf, sizeof buf, "k1 = %g is out of range [-0.4, 0.1]", options.k1);
    throw std::invalid_argument(buf);
  }
  const DrogueDesign& design = find_design(options.design);
  pose::CameraIntrinsics camera = default_camera(options.width, options.height);
  camera.k1 = options.k1;
  {
    // The plausibility checks the firmware applies to calib.yaml: a lens
    // that folds inside the image at this size is refused here, not written.
    // Only where the default lens passes them: below ~95 px a side the field
    // of view is implausible whatever k1 is (small frames for fast tests).
    char what[96];
    (void)std::snprintf(what, sizeof what, "camera (k1 = %g, %dx%d)", options.k1, options.width,
                        options.height);
    io::ErrorText err;
    const auto ok = calibration::CalibrationStatus::Ok;
    if (calibration::check_intrinsics(default_camera(options.width, options.height), what, err) ==
            ok &&
        calibration::check_intrinsics(camera, what, err) != ok) {
      throw std::invalid_argument(err.c_str());
    }
  }
  std::unique_ptr<Scenario> sc(new Scenario());
  sc->name_ = name;
  sc->design_ = &design;
  sc->options_ = options;
  const double rate = options.rate_hz;
  BackgroundKind bg = BackgroundKind::Hangar;
  bool found = false;
  if (name == "light" || name == "moderate" || name == "calm") {
    const ApproachConfig cfg = name == "light"      ? ApproachConfig::light(options.seed)
                               : name == "moderate" ? ApproachConfig::moderate(options.seed)
                                                    : ApproachConfig::calm(options.seed);
    sc->approach_ = fly_approach(cfg, rate);
    sc->trajectory_ = approach_trajectory(cfg, *sc->approach_, rate);
    sc->description_ = cfg.description;
    bg = BackgroundKind::Tanker;
    found = true;
  }
  for (const char* axis : kAxes) {
    for (const Speed& s : kSpeeds) {
      if (name == std::string(axis) + "-" + s.suffix) {
        const Axis ax = axis[0] == 'x' ? Axis::X : axis[0] == 'y' ? Axis::Y : Axis::Z;
        sc->trajectory_ = straight_move(ax, s.mps, rate);
        found = true;
      }
    }
  }
  for (const int a : kWaves) {
    if (name == "wave-" + std::to_string(a)) {
      sc->trajectory_ = wave_motion(a, rate);
      found = true;
    }
  }
  if (name == "spiral") {
    sc->trajectory_ = spiral_motion(rate);
    found = true;
  }
  if (!found) throw std::invalid_argument("unknown scenario '" + name + "' (see --list)");
  if (sc->description_.empty()) {
    for (const ScenarioInfo& info : scenario_list()) {
      if (info.name == name) sc->description_ = info.description;
    }
  }
  const double natural_s = static_cast<double>(sc->trajectory_.samples.size()) / rate;
  fit_duration(sc->trajectory_, options.duration_s);

  RenderSetup setup;
  setup.camera = camera;
  setup.drogue = design.geometry;
  setup.background = options.background.value_or(bg);
  setup.sky = options.sky.value_or(design.natural_sky);
  setup.effects.enabled = options.camera_effects;
  setup.effects.exposure = default_exposure(name, natural_s);
  setup.effects.read_noise_grey *= options.noise_scale;
  setup.effects.shot_noise_gain *= options.noise_scale;
  if (options.exposure_scale != 1.0) {
    std::vector<ExposureProfile::Point> pts = setup.effects.exposure.points();
    if (pts.empty()) pts.push_back({0.0, 1.0});
    for (ExposureProfile::Point& p : pts) p.gain *= options.exposure_scale;
    setup.effects.exposure = ExposureProfile(pts);
  }
  setup.seed = options.seed;
  sc->renderer_ = std::make_unique<SceneRenderer>(setup);
  return sc;
}

void Scenario::render(int i, imaging::ImageU8 out, TruthRow& truth) {
  if (i < 0 || i >= frame_count()) throw std::out_of_range("Scenario::render: frame out of range");
  const RelativePose* prev =
      i > 0 ? &trajectory_.samples[static_cast<std::size_t>(i - 1)] : nullptr;
  renderer_->render(trajectory_.samples[static_cast<std::size_t>(i)], prev, i, out, truth);
}

std::vector<TemplateCrop> Scenario::make_templates(int k) {
  if (k < 1) throw std::invalid_argument("make_templates: k must be >= 1");
  std::vector<TemplateCrop> crops;
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(width()) *
                                  static_cast<std::size_t>(height()));
  const imaging::ImageU8 view(frame.data(), width(), height());
  const pose::CameraModel& cam = renderer_->camera();
  const double fy = intrinsics().fy;
  const double cy = intrinsics().cy;
  const double top_of_probe = 0.62 * height();  // keep the drogue above the probe
  for (int j = 0; j < k; ++j) {
    const double f = k > 1 ? static_cast<double>(j) / (k - 1) : 0.0;
    const double range = 7.0 * std::pow(2.4 / 7.0, f);      // geometric 7 m -> 2.4 m
    const double gain = 0.75 + 0.5 * ((j * 7) % 10) / 9.0;  // 0.75 .. 1.25, shuffled
    RelativePose p;
    p.t_s = 0.0;
    // Centre so the whole drogue is above the probe and inside the frame.
    const double r_px = intrinsics().fx * renderer_->setup().drogue.outer_radius() / range;
    const double v = std::clamp(top_of_probe - r_px - 4.0, r_px + 4.0, cy);
    p.drogue_cam = Eigen::Vector3d(0.02 * (j % 3 - 1) * range, (v - cy) / fy * range, range);
    TruthRow truth;
    renderer_->render(p, nullptr, 100000 + j, view, truth, gain);
    const Eigen::Vector2d c = cam.project(p.drogue_cam);
    // The drogue's bounding square, cropped tightly as docs/templates.md
    // asks of an engineer (the crop's half side is the outer radius the
    // drogue model is measured against; a 2 px margin each side read the
    // plain design's edges 2.4 % low and its range 0.5 % short). Pixel i
    // is centred at i: the square's centre is x0 + (side - 1) / 2.
    const int side = static_cast<int>(std::lround(truth.diameter_px));
    const int x0 = static_cast<int>(std::lround(c.x() - 0.5 * (side - 1)));
    const int y0 = static_cast<int>(std::lround(c.y() - 0.5 * (side - 1)));
    const imaging::Rect roi = imaging::intersect(imaging::Rect{x0, y0, side, side}, view.bounds());
    TemplateCrop t;
    t.width = roi.width;
    t.height = roi.height;
    t.range_m = range;
    t.exposure_gain = gain;
    t.diameter_px = truth.diameter_px;
    t.pixels.resize(static_cast<std::size_t>(roi.width) * static_cast<std::size_t>(roi.height));
    for (int y = 0; y < roi.height; ++y) {
      const std::uint8_t* src = view.row(roi.y + y) + roi.x;
      std::copy(src, src + roi.width,
                t.pixels.begin() + static_cast<std::ptrdiff_t>(y) * roi.width);
    }
    crops.push_back(std::move(t));
  }
  return crops;
}

}  // namespace aarvis::sim
