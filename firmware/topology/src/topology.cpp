#include "aarvis/topology/topology.hpp"

#include "aarvis/config/mapping.hpp"

#include <cstdint>
#include <cstdio>

#ifndef AARVIS_VERSION
#define AARVIS_VERSION "0.0.0"
#endif

namespace aarvis::topology {

bool Topology::configure_pipeline(const config::Config& c, const pose::CameraIntrinsics& intrinsics,
                                  imaging::ConstImageU8 probe_mask,
                                  const io::TemplateBank& templates,
                                  io::ErrorText& error) noexcept {
  const pipeline::PipelineConfig pc = config::to_pipeline_config(c);
  if (!pipeline_.configure(pc, pose::CameraModel(intrinsics), probe_mask)) {
    error.set(
        "%s: the tracker or detector refused the configuration (check [tracker], "
        "[detector], [pose])",
        c.file);
    return false;
  }
  for (int i = 0; i < templates.count(); ++i) {
    if (!pipeline_.add_template(templates.image(i))) {
      error.set("%s/%s: template refused by the detector (too small, too large or flat)",
                c.paths.templates, templates.name(i));
      return false;
    }
  }
  return true;
}

void Topology::connect(const config::Config& c, const hal::Board& board,
                       executive::CycleWork& work) noexcept {
  app::CanLinkConfig lc;
  lc.base_id = c.can.base_id;
  lc.thr_a = c.tracker.thr_a;
  lc.thr_b_xy_px = c.tracker.thr_b_xy_px;
  lc.thr_b_width_px = c.tracker.thr_b_width_px;
  lc.thr_c_percent = c.tracker.thr_c_percent;
  unsigned v[3] = {0, 0, 0};
  (void)std::sscanf(AARVIS_VERSION, "%u.%u.%u", &v[0], &v[1], &v[2]);  // NOLINT(cert-err34-c)
  for (int i = 0; i < 3; ++i) lc.version[i] = static_cast<std::uint8_t>(v[i] & 0xFFU);
  link_.emplace(lc, board.can);

  const executive::ExecutiveConfig ec = config::to_executive_config(c);
  exec_.emplace(ec, board.clock, board.camera, work, *link_, &board.health);
}

}  // namespace aarvis::topology
