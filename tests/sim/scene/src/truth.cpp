#include "aarvis/sim/truth.hpp"

#include <cstdio>
#include <ostream>

namespace aarvis::sim {

const char* truth_csv_header() noexcept {
  return "frame,t_s,x_cam_m,y_cam_m,z_cam_m,x_probe_m,y_probe_m,z_probe_m,roll_deg,pitch_deg,"
         "yaw_deg,normal_x,normal_y,normal_z,u_px,v_px,diameter_px,bbox_x0,bbox_y0,bbox_x1,"
         "bbox_y1,frac_inside,frac_occluded,centre_visible,exposure_gain";
}

void write_truth_csv_row(std::ostream& os, const TruthRow& r) {
  char buf[512];
  const int n = std::snprintf(
      buf, sizeof buf,
      "%d,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.3f,%.3f,%.3f,%.3f,"
      "%.3f,%.3f,%.3f,%.4f,%.4f,%d,%.4f",
      r.frame, r.t_s, r.drogue_cam.x(), r.drogue_cam.y(), r.drogue_cam.z(), r.drogue_probe.x(),
      r.drogue_probe.y(), r.drogue_probe.z(), r.roll_deg, r.pitch_deg, r.yaw_deg, r.normal_cam.x(),
      r.normal_cam.y(), r.normal_cam.z(), r.u_px, r.v_px, r.diameter_px, r.bbox_x0, r.bbox_y0,
      r.bbox_x1, r.bbox_y1, r.frac_inside, r.frac_occluded, r.centre_visible ? 1 : 0,
      r.exposure_gain);
  if (n > 0) os.write(buf, n);
}

}  // namespace aarvis::sim
