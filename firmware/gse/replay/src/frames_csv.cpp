// frames.csv: one row per input frame, columns by name (csv_columns()).
#include <cmath>
#include <cstdio>
#include <fstream>

#include "replay.hpp"

namespace aarvis::replay {

namespace {

std::string num(bool defined, double v) {
  if (!defined) return {};
  char b[64];
  (void)std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
bool processed(const FrameRow& r) { return r.status == kStatusProcessed; }
// The probe outline was checked: processed, or moved (the check's verdict).
bool outlined(const FrameRow& r) { return processed(r) || r.status == kStatusMoved; }
bool tracked(const FrameRow& r) { return processed(r) && r.ran == "track"; }
// A position was computed (published or not: raw_valid is the published flag).
bool raw(const FrameRow& r) { return processed(r) && r.measured; }
// The filter's estimate whenever it has one (valid, or over the alert limit:
// filt_valid says which).
bool filtered(const FrameRow& r) { return processed(r) && (r.filtered_valid || r.have_filt_pl); }
std::string flag(bool defined, bool v) { return defined ? (v ? "1" : "0") : ""; }

// Cells of a 3-vector member, one column per axis.
template <double (FrameRow::*V)[3]>
CsvColumn axis(const char* name, int a, bool (*defined)(const FrameRow&)) {
  return {name, [a, defined](const FrameRow& r) { return num(defined(r), (r.*V)[a]); }};
}

std::vector<CsvColumn> make_columns() {
  std::vector<CsvColumn> c = {
      {"frame", [](const FrameRow& r) { return std::to_string(r.frame); }},
      {"status", [](const FrameRow& r) { return r.status; }},
      {"t_s", [](const FrameRow& r) { return num(true, r.t_s); }},
      // cycle and state: every frame a cycle saw (not the undelivered ones)
      {"cycle", [](const FrameRow& r) { return r.state.empty() ? "" : std::to_string(r.cycle); }},
      {"state", [](const FrameRow& r) { return r.state; }},
      {"ran", [](const FrameRow& r) { return processed(r) ? r.ran : ""; }},
      {"L", [](const FrameRow& r) { return processed(r) ? std::to_string(r.lost_flag) : ""; }},
  };
  const char* roi[4] = {"roi_x", "roi_y", "roi_w", "roi_h"};
  for (int i = 0; i < 4; ++i) {
    c.push_back({roi[i], [i](const FrameRow& r) { return num(processed(r) && r.roi_valid, r.roi[i]); }});
  }
  c.push_back({"levels", [](const FrameRow& r) { return processed(r) ? std::to_string(r.levels) : ""; }});
  const char* mae[4] = {"mae_l0", "mae_l1", "mae_l2", "mae_l3"};
  for (int l = 0; l < 4; ++l) {
    c.push_back({mae[l], [l](const FrameRow& r) { return num(tracked(r) && l < r.levels, r.mae[l]); }});
  }
  c.push_back({"mae_coarse", [](const FrameRow& r) { return num(tracked(r), r.mae_coarse); }});
  c.push_back({"inside_pct", [](const FrameRow& r) { return num(tracked(r), r.inside_percent); }});
  c.push_back({"jump_xy_px", [](const FrameRow& r) { return num(tracked(r), r.jump_xy_px); }});
  c.push_back({"jump_w_px", [](const FrameRow& r) { return num(tracked(r), r.jump_w_px); }});
  c.push_back({"criterion", [](const FrameRow& r) { return processed(r) ? r.criterion : ""; }});
  c.push_back({"raw_valid", [](const FrameRow& r) { return flag(processed(r), r.raw_valid); }});
  c.push_back(axis<&FrameRow::cam_m>("cam_x_m", 0, raw));
  c.push_back(axis<&FrameRow::cam_m>("cam_y_m", 1, raw));
  c.push_back(axis<&FrameRow::cam_m>("cam_z_m", 2, raw));
  c.push_back(axis<&FrameRow::raw_m>("probe_x_m", 0, raw));
  c.push_back(axis<&FrameRow::raw_m>("probe_y_m", 1, raw));
  c.push_back(axis<&FrameRow::raw_m>("probe_z_m", 2, raw));
  c.push_back(axis<&FrameRow::raw_sigma_m>("probe_sx_m", 0, raw));
  c.push_back(axis<&FrameRow::raw_sigma_m>("probe_sy_m", 1, raw));
  c.push_back(axis<&FrameRow::raw_sigma_m>("probe_sz_m", 2, raw));
  c.push_back({"filt_valid", [](const FrameRow& r) { return flag(processed(r), r.filtered_valid); }});
  c.push_back(axis<&FrameRow::filt_m>("filt_x_m", 0, filtered));
  c.push_back(axis<&FrameRow::filt_m>("filt_y_m", 1, filtered));
  c.push_back(axis<&FrameRow::filt_m>("filt_z_m", 2, filtered));
  c.push_back(axis<&FrameRow::filt_sigma_m>("filt_sx_m", 0, filtered));
  c.push_back(axis<&FrameRow::filt_sigma_m>("filt_sy_m", 1, filtered));
  c.push_back(axis<&FrameRow::filt_sigma_m>("filt_sz_m", 2, filtered));
  c.push_back({"latency_s", [](const FrameRow& r) { return num(processed(r), r.latency_s); }});
  auto truth = [](const FrameRow& r) { return r.truth_valid; };
  c.push_back(axis<&FrameRow::truth_m>("true_x_m", 0, truth));
  c.push_back(axis<&FrameRow::truth_m>("true_y_m", 1, truth));
  c.push_back(axis<&FrameRow::truth_m>("true_z_m", 2, truth));
  // the truth at the instant DROGUE_POS (filt_*) is for: exposure + latency
  auto truth_send = [](const FrameRow& r) { return r.truth_send_valid; };
  c.push_back(axis<&FrameRow::truth_send_m>("true_send_x_m", 0, truth_send));
  c.push_back(axis<&FrameRow::truth_send_m>("true_send_y_m", 1, truth_send));
  c.push_back(axis<&FrameRow::truth_send_m>("true_send_z_m", 2, truth_send));
  c.push_back({"frac_inside", [](const FrameRow& r) { return num(r.truth_valid, r.frac_inside); }});
  c.push_back({"centre_visible", [](const FrameRow& r) {
                 return r.truth_valid ? std::to_string(r.centre_visible) : "";
               }});
  // Integrity (docs/integrity.md).
  c.push_back({"measured", [](const FrameRow& r) { return flag(processed(r), r.measured); }});
  c.push_back({"integrity", [](const FrameRow& r) { return processed(r) ? r.integrity : ""; }});
  auto pl = [](const FrameRow& r) { return processed(r) && r.pl_valid; };
  c.push_back(axis<&FrameRow::pl_m>("pl_x_m", 0, pl));
  c.push_back(axis<&FrameRow::pl_m>("pl_y_m", 1, pl));
  c.push_back(axis<&FrameRow::pl_m>("pl_z_m", 2, pl));
  auto filt_pl = [](const FrameRow& r) { return processed(r) && r.have_filt_pl; };
  c.push_back(axis<&FrameRow::filt_pl_m>("filt_pl_x_m", 0, filt_pl));
  c.push_back(axis<&FrameRow::filt_pl_m>("filt_pl_y_m", 1, filt_pl));
  c.push_back(axis<&FrameRow::filt_pl_m>("filt_pl_z_m", 2, filt_pl));
  c.push_back({"appearance_zncc", [](const FrameRow& r) {
                 return num(processed(r) && std::isfinite(r.appearance_zncc), r.appearance_zncc);
               }});
  c.push_back({"rim_scale_err", [](const FrameRow& r) {
                 return num(processed(r) && std::isfinite(r.rim_scale_error), r.rim_scale_error);
               }});
  c.push_back({"centre_ratio_err", [](const FrameRow& r) {
                 return num(processed(r) && std::isfinite(r.centre_ratio_error),
                            r.centre_ratio_error);
               }});
  c.push_back({"inclination_deg", [](const FrameRow& r) {
                 return num(processed(r) && std::isfinite(r.inclination_deg), r.inclination_deg);
               }});
  c.push_back({"probe_outline", [](const FrameRow& r) {
                 return outlined(r) ? r.probe_outline : std::string();
               }});
  c.push_back({"probe_outline_share", [](const FrameRow& r) {
                 return num(outlined(r) && std::isfinite(r.probe_outline_share),
                            r.probe_outline_share);
               }});
  c.push_back({"probe_outline_zoom", [](const FrameRow& r) {
                 return num(outlined(r) && std::isfinite(r.probe_outline_zoom),
                            r.probe_outline_zoom);
               }});
  c.push_back({"probe_outline_zoom_score", [](const FrameRow& r) {
                 return num(outlined(r) && std::isfinite(r.probe_outline_zoom_score),
                            r.probe_outline_zoom_score);
               }});
  return c;
}

}  // namespace

std::vector<CsvColumn> csv_columns() { return make_columns(); }

void write_csv(const std::vector<FrameRow>& rows, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw InputError(path + ": cannot write");
  const std::vector<CsvColumn> cols = csv_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) o << (i > 0 ? "," : "") << cols[i].name;
  o << '\n';
  for (const FrameRow& r : rows) {
    for (std::size_t i = 0; i < cols.size(); ++i) o << (i > 0 ? "," : "") << cols[i].cell(r);
    o << '\n';
  }
  o.close();
  if (!o) throw InputError(path + ": write failed");
}

}  // namespace aarvis::replay
