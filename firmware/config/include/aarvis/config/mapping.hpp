#pragma once
// The one mapping from the board configuration (config::Config, read by
// config::load) to the components' configurations. Every threshold the
// config file names comes from it; what it does not name keeps the
// component's default. The firmware's topology (firmware/topology) and the
// evaluation suite (tests/eval) both map through here.
//
// Plain functions of fixed-size data: no heap, no exceptions.
#include "aarvis/can_link/can_link.hpp"
#include "aarvis/config/config.hpp"
#include "aarvis/config/drogue_model_file.hpp"
#include "aarvis/detector/drogue_model.hpp"
#include "aarvis/detector/detector.hpp"
#include "aarvis/executive/executive.hpp"
#include "aarvis/pipeline/drogue_pipeline.hpp"
#include "aarvis/pose/pose.hpp"
#include "aarvis/recorder/recorder.hpp"
#include "aarvis/tracker/tracker.hpp"

namespace aarvis::config {

// [tracker]: levels, thrA, thrB (x/y, width), thrC (percent -> share),
// epsilon, iterations, patience, illumination, the MAE's photometric band.
tracker::TrackerConfig to_tracker_config(const Config& c) noexcept;

// [detector]: ccThr, the dark threshold; [pose]: the drogue-to-centre
// diameter ratio.
detector::DetectorConfig to_detector_config(const Config& c) noexcept;

// [pose]: the drogue and centre diameters, the pixel noise. (The estimator is
// the pipeline's: to_estimator.)
pose::PoseConfig to_pose_config(const Config& c) noexcept;
pose::Estimator to_estimator(const Config& c) noexcept;

// The three above and the estimator; the pipeline's other settings keep
// their defaults.
pipeline::PipelineConfig to_pipeline_config(const Config& c) noexcept;

// A drogue model file's edges as fractions of its outer radius; Ok, or the
// detector's objection and the edge (index into the file's arrays).
detector::ModelError to_drogue_model(const DrogueModelFile& f, detector::DrogueModel& out,
                                     int* bad_edge) noexcept;

// [loop] (period, late wake-up, stage budgets, acquire timeout, stale-frame
// age, STATUS rate -> every Nth cycle), [camera] (the frame size the
// executive accepts), [filter].
executive::ExecutiveConfig to_executive_config(const Config& c) noexcept;

// [can] base ID; [tracker] thrA, thrB, thrC for the DROGUE_CRITERIA fired
// bits (firmware/can_link/README.md says why the link compares them itself).
// The version bytes are the topology's (firmware/version).
can_link::CanLinkConfig to_can_link_config(const Config& c) noexcept;

// [recorder]: on/off, folder, mode, decimation, segment and total caps, ring.
recorder::RecorderConfig to_recorder_config(const Config& c) noexcept;

}  // namespace aarvis::config
