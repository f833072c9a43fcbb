#pragma once
// Named refuelling scenarios: a trajectory, a background, an exposure
// profile and the synthetic camera, ready to render any frame.
//
//   light, moderate        6 m pre-contact approaches flown by the receiver
//                          in Dryden turbulence (moderate: out of view spell)
//   calm                   the same approach in still air
//   x-400 ... z-2000       straight moves at 400, 1000, 2000 mm/s
//   wave-5, -10, -20       vertical wave with drogue pitch +-5/10/20 deg
//   spiral                 spiral approach, drogue passes behind the probe
//                          (up to 91 % hidden, centre in the image)
//
// Rendering frame i depends only on (name, options, i): the host-sim board
// renders live, aarvis-sim writes the frames to disk, both get the same
// bytes.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "aarvis/imaging/image.hpp"
#include "aarvis/sim/receiver_approach.hpp"
#include "aarvis/sim/scene_renderer.hpp"
#include "aarvis/sim/trajectory.hpp"
#include "aarvis/sim/truth.hpp"

namespace aarvis::sim {

struct Options {
  std::uint64_t seed = 1;
  // The board camera's rate (camera.frame_rate_hz = 60 in both boards'
  // config.toml, the paper's XCD-V60): a scenario rendered by default plays
  // on aarvis-fw and aarvis-replay as it is. 30 Hz stays available.
  double rate_hz = 60.0;
  double duration_s = 0.0;  // 0: the scenario's natural length
  int width = 640;
  int height = 480;
  std::optional<BackgroundKind> background;  // default: the scenario's own
  bool camera_effects = true;                // false: ideal images
  double noise_scale = 1.0;     // multiplies the sensor noise (read and shot), >= 0
  double exposure_scale = 1.0;  // multiplies every gain of the exposure profile, > 0
  std::string design = "standard";  // drogue_designs(): the drogue drawn and its template bank
  std::optional<SkyTone> sky;       // default: the design's natural sky
  double k1 = -0.05;                // lens radial distortion, [-0.4, 0.1], renderer and calib.yaml
};

struct ScenarioInfo {
  std::string name;
  std::string description;
};

// Every scenario name with a one-line description.
std::vector<ScenarioInfo> scenario_list();

// A reference template crop for the detector (paper sec. 4.3: K = 10
// images of the drogue at various scales and lighting).
struct TemplateCrop {
  std::vector<std::uint8_t> pixels;  // packed rows
  int width = 0;
  int height = 0;
  double range_m = 0.0;
  double exposure_gain = 1.0;
  double diameter_px = 0.0;
  imaging::ConstImageU8 view() const noexcept {
    return imaging::ConstImageU8(pixels.data(), width, height);
  }
};

class Scenario {
 public:
  // Throws std::invalid_argument for an unknown name or bad options.
  static std::unique_ptr<Scenario> make(const std::string& name, const Options& options);

  const std::string& name() const noexcept { return name_; }
  const std::string& description() const noexcept { return description_; }
  const Options& options() const noexcept { return options_; }
  int frame_count() const noexcept { return static_cast<int>(trajectory_.samples.size()); }
  double rate_hz() const noexcept { return trajectory_.rate_hz; }
  int width() const noexcept { return renderer_->width(); }
  int height() const noexcept { return renderer_->height(); }
  BackgroundKind background() const noexcept { return renderer_->setup().background; }
  SkyTone sky() const noexcept { return renderer_->setup().sky; }
  const DrogueDesign& design() const noexcept { return *design_; }
  const pose::CameraIntrinsics& intrinsics() const noexcept { return renderer_->setup().camera; }
  const RelativePose& pose(int i) const {
    return trajectory_.samples.at(static_cast<std::size_t>(i));
  }
  const Trajectory& trajectory() const noexcept { return trajectory_; }
  // The receiver's flight, for the approach scenarios (else nullptr).
  const ApproachRun* approach() const noexcept { return approach_ ? &*approach_ : nullptr; }
  imaging::ConstImageU8 probe_mask() const noexcept { return renderer_->probe_mask(); }
  SceneRenderer& renderer() noexcept { return *renderer_; }

  // Renders frame i (0 <= i < frame_count()) into out (width x height).
  void render(int i, imaging::ImageU8 out, TruthRow& truth);

  // K reference crops of the drogue (the scenario's design) rendered with
  // this scenario's background, sky and camera, at ranges from 7 m to 2.4 m
  // and varied exposure.
  std::vector<TemplateCrop> make_templates(int k = 10);

 private:
  Scenario() = default;
  std::string name_;
  std::string description_;
  Options options_;
  Trajectory trajectory_;
  std::optional<ApproachRun> approach_;
  std::unique_ptr<SceneRenderer> renderer_;
  const DrogueDesign* design_ = nullptr;  // in drogue_designs()
};

}  // namespace aarvis::sim
