#include "aarvis/topology/topology.hpp"

#include <cmath>

#include "aarvis/config/mapping.hpp"
#include "aarvis/version/version.hpp"

namespace aarvis::topology {

bool Topology::configure_pipeline(const config::Config& c, const pose::CameraIntrinsics& intrinsics,
                                  imaging::ConstImageU8 probe_mask,
                                  const io::TemplateBank& templates,
                                  const config::DrogueModelFile* model_file,
                                  io::ErrorText& error) noexcept {
  pipeline::PipelineConfig pc = config::to_pipeline_config(c);
  if (model_file != nullptr) {
    // One drogue: the model's diameters are the ones the pose scales with.
    const auto differs = [](double a, double b) { return !(std::fabs(a / b - 1.0) <= 0.005); };
    if (differs(model_file->outer_diameter_m, c.pose.drogue_diameter_m) ||
        differs(model_file->centre_diameter_m, c.pose.centre_diameter_m)) {
      error.set("%s: outer/centre diameter %.4f/%.4f m, but pose.drogue_diameter_m/"
                "centre_diameter_m in %s say %.4f/%.4f m: a model of another drogue",
                c.paths.drogue_model, model_file->outer_diameter_m, model_file->centre_diameter_m,
                c.file, c.pose.drogue_diameter_m, c.pose.centre_diameter_m);
      return false;
    }
    int bad = -1;
    const detector::ModelError e = config::to_drogue_model(*model_file, pc.model, &bad);
    if (e != detector::ModelError::Ok) {
      error.set("%s: drogue_model.edge_radius_m element %d: %s", c.paths.drogue_model, bad,
                detector::to_string(e));
      return false;
    }
    pc.model_from_templates = false;
  }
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
