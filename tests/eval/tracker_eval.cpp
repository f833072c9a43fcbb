#include "tracker_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

#include "aarvis/config/config.hpp"
#include "aarvis/config/mapping.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::eval {

tracker::TrackerConfig board_tracker_config(const std::string& source_dir) {
  const std::string path = source_dir + "/bsp/host-sim/config.toml";
  static config::Config c;         // large fixed-size struct
  static config::ConfigText text;  // the file's bytes while it is read (64 KiB)
  io::ErrorText err;
  if (!config::load(path.c_str(), "/nonexistent-scenario", text, c, err)) {
    throw std::runtime_error(err.c_str());
  }
  return config::to_tracker_config(c);
}

tracker::RoiF truth_roi(const sim::TruthRow& t) {
  const double side = t.diameter_px;
  tracker::RoiF r;
  r.x = static_cast<float>(t.u_px + 0.5 - 0.5 * side);
  r.y = static_cast<float>(t.v_px + 0.5 - 0.5 * side);
  r.width = static_cast<float>(side);
  r.height = static_cast<float>(side);
  return r;
}

namespace {
tracker::Tracker& the_tracker() {
  static tracker::Tracker t{tracker::TrackerConfig{}};  // several MB: one instance
  return t;
}
}  // namespace

MaskRun run_masks(const std::string& source_dir, const std::string& name, bool masks,
                  std::optional<sim::BackgroundKind> background) {
  sim::Options opt;
  opt.rate_hz = 60.0;
  opt.background = background;
  auto sc = sim::Scenario::make(name, opt);
  tracker::TrackerConfig cfg = board_tracker_config(source_dir);
  cfg.use_drogue_mask = masks;
  cfg.use_probe_mask = masks;
  tracker::Tracker& trk = the_tracker();
  if (!trk.configure(cfg)) throw std::runtime_error("tracker refused the board configuration");
  (void)trk.set_probe_mask(sc->probe_mask());
  std::vector<std::uint8_t> px(static_cast<std::size_t>(sc->width()) *
                               static_cast<std::size_t>(sc->height()));
  const imaging::ImageU8 frame(px.data(), sc->width(), sc->height());
  MaskRun r;
  r.scenario = name;
  if (background) r.scenario += std::string("+") + sim::to_string(*background);
  r.masks = masks;
  bool tracking = false;
  for (int i = 0; i < sc->frame_count(); ++i) {
    sim::TruthRow t;
    sc->render(i, frame, t);
    ++r.frames;
    const double vis = t.frac_inside * (1.0 - t.frac_occluded);
    const bool centre_in = t.u_px >= 0 && t.v_px >= 0 && t.u_px < sc->width() &&
                           t.v_px < sc->height();
    // (Re-)initialised from the truth once the drogue is nearly whole in
    // view: a template taken from a partial view keeps the hidden pixels
    // unused for its whole life (thrC is relative to it), so the next pass
    // behind the probe would end it at ~60 % occlusion (spiral). The firmware
    // retakes such a template (pipeline incomplete_refresh_margin); the
    // tracker alone cannot.
    const bool recoverable = t.centre_visible && vis >= 0.9;
    if (!tracking) {
      if (recoverable && trk.init(frame, truth_roi(t)) == tracker::InitStatus::Ok) {
        tracking = true;
      }
      continue;
    }
    const tracker::TrackResult res = trk.step(frame);
    if (res.lost) {
      tracking = false;
      if (vis >= 0.2 && centre_in) {
        ++r.losses_in_view;
        if (r.first_failure < 0) r.first_failure = i;
      }
      continue;
    }
    ++r.tracked;
    const double cx = static_cast<double>(res.roi.x) + 0.5 * static_cast<double>(res.roi.width);
    const double cy = static_cast<double>(res.roi.y) + 0.5 * static_cast<double>(res.roi.height);
    const double err = std::hypot(cx - (t.u_px + 0.5), cy - (t.v_px + 0.5));
    if (err > 0.25 * t.diameter_px) {
      ++r.drifts;
      if (r.first_failure < 0) r.first_failure = i;
      tracking = false;  // re-initialise: count each drift once
      continue;
    }
    r.max_centre_err_px = std::max(r.max_centre_err_px, err);
    r.max_occlusion_tracked = std::max(r.max_occlusion_tracked, 1.0 - vis);
  }
  return r;
}

std::string format_mask_run(const MaskRun& r) {
  char b[320];
  (void)std::snprintf(b, sizeof b,
                      "MASKS|%s|%s|frames=%d|tracked=%d|losses_in_view=%d|drifts=%d|"
                      "first_failure=%d|max_centre_err_px=%.1f|max_occl_tracked=%.2f",
                      r.scenario.c_str(), r.masks ? "with" : "without", r.frames, r.tracked,
                      r.losses_in_view, r.drifts, r.first_failure, r.max_centre_err_px,
                      r.max_occlusion_tracked);
  return b;
}

}  // namespace aarvis::eval
