#pragma once
// The flight topology: which component is connected to which, and nothing
// else (as an F Prime topology). It owns the components of one firmware
// instance -- the vision pipeline (detector -> tracker -> pose), the CAN link
// and the 60 Hz executive -- and wires them to a board's hal::Board from the
// board configuration. Two instances share nothing.
//
// Two steps, so a board can decorate the pipeline's work (host-sim's fault
// injection) before the executive is built:
//   configure_pipeline(...)  the pipeline from the config, calibration, probe
//                            mask and template bank;
//   connect(board, work)     the CAN link on board.can and the executive on
//                            board.clock/camera/health running `work`.
// Init only; nothing here allocates (the owner places the Topology, ~16 MB of
// fixed buffers, in init-time storage).
#include <optional>

#include "aarvis/config/drogue_model_file.hpp"

#include "aarvis/can_link/can_link.hpp"
#include "aarvis/config/config.hpp"
#include "aarvis/executive/executive.hpp"
#include "aarvis/hal/board.hpp"
#include "aarvis/imaging/image.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/io/template_bank.hpp"
#include "aarvis/pipeline/drogue_pipeline.hpp"
#include "aarvis/pose/camera_model.hpp"

namespace aarvis::topology {

class Topology {
 public:
  // Every threshold comes from the config file; what it does not name keeps
  // the component default. False, with the file and table named, if the
  // pipeline refuses the configuration or a template.
  // model_file: the drogue model file paths.drogue_model names (its
  // diameters must be pose's), or null: measured from the bank.
  bool configure_pipeline(const config::Config& config, const pose::CameraIntrinsics& intrinsics,
                          imaging::ConstImageU8 probe_mask, const io::TemplateBank& templates,
                          const config::DrogueModelFile* model_file,
                          io::ErrorText& error) noexcept;
  // After configure_pipeline(): the CAN link on board.can, and the executive
  // running `work` (the pipeline, or a decorator of it).
  void connect(const config::Config& config, const hal::Board& board,
               executive::CycleWork& work) noexcept;

  pipeline::DroguePipeline& pipeline() noexcept { return pipeline_; }
  const pipeline::DroguePipeline& pipeline() const noexcept { return pipeline_; }
  // Valid after connect().
  executive::Executive& executive() noexcept { return *exec_; }
  const executive::Executive& executive() const noexcept { return *exec_; }
  const can_link::CanLink& link() const noexcept { return *link_; }
  bool connected() const noexcept { return exec_.has_value(); }

 private:
  pipeline::DroguePipeline pipeline_;
  std::optional<can_link::CanLink> link_;
  std::optional<executive::Executive> exec_;
};

}  // namespace aarvis::topology
