#pragma once
// Ground truth for one frame: one row of truth.csv (columns documented in
// docs/simulator.md).
#include <iosfwd>

#include <Eigen/Core>

namespace aarvis::sim {

struct TruthRow {
  int frame = 0;
  double t_s = 0.0;
  Eigen::Vector3d drogue_cam = Eigen::Vector3d::Zero();  // coupling centre, camera frame (m)
  Eigen::Vector3d drogue_probe =
      Eigen::Vector3d::Zero();  // same, probe frame (X fwd, Y right, Z down)
  double roll_deg = 0.0;  // drogue attitude relative to the probe axes (ZYX: yaw, pitch, roll)
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  Eigen::Vector3d normal_cam = Eigen::Vector3d::UnitZ();  // drogue axis, camera frame
  double u_px = 0.0;  // image of the coupling centre (distorted pixel coordinates)
  double v_px = 0.0;
  double diameter_px = 0.0;  // diameter of the circle with the projected rim's area
  double bbox_x0 = 0.0;      // bounding box of the projected rim (px, unclipped)
  double bbox_y0 = 0.0;
  double bbox_x1 = 0.0;
  double bbox_y1 = 0.0;
  double frac_inside = 0.0;     // share of the projected drogue area inside the image
  double frac_occluded = 0.0;   // share of the in-image drogue pixels under the probe
  bool centre_visible = false;  // >= 95 % of the dark centre is in the image and unoccluded
  double exposure_gain = 1.0;
};

// "frame,t_s,x_cam_m,..." (no newline).
const char* truth_csv_header() noexcept;
// One CSV row (no newline), fixed formatting so output is byte-stable.
void write_truth_csv_row(std::ostream& os, const TruthRow& r);

}  // namespace aarvis::sim
