#include "aarvis/topology/topology.hpp"

#include "aarvis/config/mapping.hpp"
#include "aarvis/version/version.hpp"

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
  can_link::CanLinkConfig lc = config::to_can_link_config(c);
  lc.version[0] = version::kMajor;
  lc.version[1] = version::kMinor;
  lc.version[2] = version::kPatch;
  link_.emplace(lc, board.can);

  const executive::ExecutiveConfig ec = config::to_executive_config(c);
  exec_.emplace(ec, board.clock, board.camera, work, *link_, &board.health);
}

}  // namespace aarvis::topology
