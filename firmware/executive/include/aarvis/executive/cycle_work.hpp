#pragma once
// The work of one 60 Hz cycle, as the executive sees it: two stages it times
// separately (detect-or-track, then pose). The vision pipeline implements
// this interface; the executive owns the acquisition before and the
// filtering and publishing after.
#include <cstdint>

#include <Eigen/Core>

#include "aarvis/hal/camera.hpp"

namespace aarvis::executive {

// What the executive got from the camera this cycle.
enum class FrameCondition : std::uint8_t {
  Fresh,     // a frame not seen before, younger than the stale-frame age: process it
  Stale,     // a frame not seen before but older than the stale-frame age: reported only
  Repeated,  // the camera handed out the frame already processed (same sequence)
  Missing,   // no usable frame: camera status says why (Timeout, WrongFormat, ...)
  Unusable,  // a fresh frame whose pixels are nearly all black or all saturated
  Frozen,    // a fresh frame (new sequence) whose image is the last frame's: a stuck
             // sensor, ISP or DMA buffer handing out old content; not processed
};

struct CycleInput {
  const hal::Frame* frame = nullptr;  // non-null only when condition == Fresh
  hal::CameraStatus camera = hal::CameraStatus::Ok;
  FrameCondition condition = FrameCondition::Missing;
  std::int64_t now_ns = 0;       // wake-up time of this cycle (monotonic)
  std::int64_t deadline_ns = 0;  // the period boundary this cycle runs for
};

// The pipeline's state machine, as reported on CAN.
enum class VisionState : std::uint8_t {
  Detecting,  // L = 1: searching the frame for the drogue
  Tracking,   // HMPMR-ICIA is following the drogue
};

// The paper's switching criteria of the last tracked frame (section 4.1).
struct TrackCriteria {
  double mae = 0.0;             // grey levels, coarsest level (thrA)
  double jump_xy_px = 0.0;      // ROI position change (thrB, x/y)
  double jump_width_px = 0.0;   // ROI width change (thrB, scale)
  double inside_percent = 0.0;  // template pixels inside the image (thrC)
};

// Output of the pose stage for this cycle's frame.
struct Measurement {
  bool valid = false;  // a position was measured from this cycle's frame
  VisionState state = VisionState::Detecting;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // probe frame
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();     // 1-sigma per axis
  std::int64_t exposure_ns = 0;
  std::uint32_t frame_sequence = 0;
  TrackCriteria criteria;
  // Integrity (docs/integrity.md): the pipeline's reason word (integrity::Fault
  // bits; with a fault bit set, valid is false) and the bound its scale
  // monitor puts on the position's bias, per probe axis [m].
  std::uint16_t integrity = 0;
  Eigen::Vector3d bias_m = Eigen::Vector3d::Zero();
  // The work found this frame's image off where the camera puts it (the
  // probe's outline moved: a shifted raster, a slipped mount, a mirrored or
  // defocused image). Not a measurement, and a camera fault: the executive
  // latches STATUS CameraFault for it, as for a frozen image.
  bool image_moved = false;
};

class CycleWork {
 public:
  CycleWork() = default;
  CycleWork(const CycleWork&) = delete;
  CycleWork& operator=(const CycleWork&) = delete;
  CycleWork(CycleWork&&) = delete;
  CycleWork& operator=(CycleWork&&) = delete;
  virtual ~CycleWork() = default;

  // Stage "detect or track". Called every cycle the executive is in Track
  // mode; in.frame is null unless the frame is fresh (then the work must
  // not read pixels and keeps its state).
  virtual void detect_or_track(const CycleInput& in) noexcept = 0;
  // Stage "pose": the probe-frame position of what detect_or_track found in
  // this cycle; out.valid = false if nothing was found or no fresh frame.
  virtual void estimate_pose(Measurement& out) noexcept = 0;
  // Back to detection (COMMAND reset, or leaving standby).
  virtual void reset() noexcept = 0;
};

}  // namespace aarvis::executive
