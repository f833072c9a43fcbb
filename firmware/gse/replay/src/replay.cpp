#include "replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "aarvis/config/config.hpp"
#include "aarvis/integrity/faults.hpp"
#include "aarvis/io/pgm.hpp"
#include "aarvis/sim/truth_table.hpp"
#include "aarvis/bsp/host_sim_board.hpp"
#include "aarvis/hal/sim/scenario_camera.hpp"
#include "out_dir.hpp"
#include "steps.hpp"
#include "integrity_report.hpp"

#ifndef AARVIS_SOURCE_DIR
#define AARVIS_SOURCE_DIR "."
#endif

namespace aarvis::replay {

namespace fs = std::filesystem;

// Shared with report.cpp (steps.hpp).
std::string frame_name(std::uint32_t k) {
  char b[32];
  (void)std::snprintf(b, sizeof b, "%06u.pgm", k);
  return b;
}

bool is_file(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// A width x height frame read with io::read_pgm (the firmware's own reader);
// InputError naming the file and what is wrong otherwise.
std::vector<std::uint8_t> read_frame(const std::string& path, int width, int height) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  int w = 0;
  int h = 0;
  io::ErrorText err;
  const io::PgmStatus st = io::read_pgm(path.c_str(), px.data(), px.size(), w, h, err);
  const std::string says =
      "the configuration says " + std::to_string(width) + "x" + std::to_string(height);
  if (st == io::PgmStatus::TooLarge) throw InputError(std::string(err.c_str()) + "; " + says);
  if (st != io::PgmStatus::Ok) throw InputError(err.c_str());
  if (w != width || h != height) {
    throw InputError(path + ": frame is " + std::to_string(w) + "x" + std::to_string(h) + ", " +
                     says);
  }
  return px;
}

std::string fmt(const char* f, double v) {
  char b[64];
  (void)std::snprintf(b, sizeof b, f, v);
  return b;
}

namespace {

// ---------------------------------------------------------------- PGM ----

void write_frame(const std::string& path, const std::uint8_t* px, int w, int h) {
  io::ErrorText err;
  if (io::write_pgm(path.c_str(), imaging::ConstImageU8(px, w, h), err) != io::PgmStatus::Ok) {
    throw InputError(err.c_str());
  }
}

// ---------------------------------------------------------------- truth ----

// truth.csv's columns the rows carry beyond the position (sim::TruthTable).
constexpr const char* kTruthU = "u_px";
constexpr const char* kTruthV = "v_px";
constexpr const char* kTruthInside = "frac_inside";
constexpr const char* kTruthCentre = "centre_visible";

double truth_value(const sim::TruthTable& t, std::uint32_t k, const char* name, double absent) {
  return t.has_column(name) ? t.value(k, name) : absent;
}

// ---------------------------------------------------------------- names ----

const char* criterion_name(tracker::Criterion c) {
  switch (c) {
    case tracker::Criterion::None:
      return "none";
    case tracker::Criterion::MaeCoarse:
      return "thrA_mae";
    case tracker::Criterion::RoiJump:
      return "thrB_jump";
    case tracker::Criterion::RoiScaleJump:
      return "thrB_scale";
    case tracker::Criterion::InImageShare:
      return "thrC_in_image";
    case tracker::Criterion::Diverged:
      return "diverged";
    case tracker::Criterion::NotInitialised:
      return "not_initialised";
    case tracker::Criterion::InitFailed:
      return "init_failed";
    case tracker::Criterion::BadFrame:
      return "bad_frame";
  }
  return "?";
}

const char* state_name(executive::OutputState s) {
  switch (s) {
    case executive::OutputState::Standby:
      return "standby";
    case executive::OutputState::Detecting:
      return "detect";
    case executive::OutputState::Tracking:
      return "track";
    case executive::OutputState::Coasting:
      return "coast";
    case executive::OutputState::Lost:
      return "lost";
  }
  return "?";
}

struct ObserverContext {
  app::Firmware* fw = nullptr;
  std::vector<FrameRow>* rows = nullptr;
  double rate_hz = 60.0;
  const std::function<void(std::uint32_t)>* progress = nullptr;
};

// Why a frame a cycle saw was not processed; nullptr: it was (or the cycle
// had no new frame: a repeat, or none).
const char* unprocessed_status(const executive::CycleRecord& r) {
  switch (r.frame) {
    case executive::FrameCondition::Fresh:
      return r.report.state == executive::OutputState::Standby ? kStatusStandby : nullptr;
    case executive::FrameCondition::Unusable:
      return kStatusUnusable;
    case executive::FrameCondition::Frozen:
      return kStatusFrozen;
    case executive::FrameCondition::Stale:
      return kStatusStale;
    case executive::FrameCondition::Repeated:
    case executive::FrameCondition::Missing:
      break;
  }
  return nullptr;
}

// The probe outline check's figures of this frame (moved rows too).
void fill_outline(const pipeline::PipelineReport& pr, FrameRow& row) {
  row.probe_outline = pipeline::probe_outline_name(pr.probe_outline);
  row.probe_outline_share = static_cast<double>(pr.probe_outline_share);
  row.probe_outline_zoom = static_cast<double>(pr.probe_outline_zoom);
  row.probe_outline_zoom_score = static_cast<double>(pr.probe_outline_zoom_score);
}

void observe(const executive::CycleRecord& r, void* c) {
  auto& ctx = *static_cast<ObserverContext*>(c);
  const bool fresh = r.frame == executive::FrameCondition::Fresh;
  const char* why = unprocessed_status(r);
  if (!fresh && why == nullptr) return;  // no new frame this cycle
  const pipeline::PipelineReport& pr = ctx.fw->pipeline_report();
  if (fresh && why == nullptr && !pr.processed) why = kStatusStandby;
  // The work's verdict on the image (the probe outline moved), as the
  // executive got it: it latched CameraFault in STATUS for it.
  if (fresh && why == nullptr && r.measurement.image_moved) why = kStatusMoved;
  FrameRow row;
  row.frame = r.frame_sequence;
  row.t_s = static_cast<double>(r.frame_sequence) / ctx.rate_hz;
  row.cycle = r.report.cycle;
  row.state = state_name(r.report.state);
  if (why != nullptr) {
    row.status = why;
    if (why == kStatusMoved) fill_outline(pr, row);  // why it moved
    ctx.rows->push_back(row);
    return;
  }
  row.ran = pr.stage == pipeline::Stage::Track ? "track" : "detect";
  row.lost_flag = pr.found ? 0 : 1;
  row.roi_valid = pr.found;
  if (pr.found) {
    row.roi[0] = static_cast<double>(pr.roi.x);
    row.roi[1] = static_cast<double>(pr.roi.y);
    row.roi[2] = static_cast<double>(pr.roi.width);
    row.roi[3] = static_cast<double>(pr.roi.height);
  }
  if (pr.stage == pipeline::Stage::Track) {
    row.levels = pr.track.levels_used;
    for (int l = 0; l < pr.track.levels_used && l < 4; ++l) {
      row.mae[l] = static_cast<double>(pr.track.mae[l]);
    }
    row.criterion = criterion_name(pr.track.criterion);
  } else if (pr.detection.found) {
    row.criterion = pr.init == tracker::InitStatus::Ok ? "detected" : "detected_init_refused";
  } else {
    row.criterion = "not_detected";
  }
  const executive::TrackCriteria& k = r.measurement.criteria;
  row.mae_coarse = k.mae;
  row.inside_percent = k.inside_percent;
  row.jump_xy_px = k.jump_xy_px;
  row.jump_w_px = k.jump_width_px;
  row.raw_valid = r.report.raw_valid;
  row.measured = r.measurement.valid || integrity::has_fault(r.measurement.integrity);
  if (row.measured && pr.pose_status == pose::PoseStatus::Ok) {
    for (int a = 0; a < 3; ++a) {
      row.cam_m[a] = pr.pose.t_cam[a];
      row.raw_m[a] = r.measurement.position_m[a];
      row.raw_sigma_m[a] = r.measurement.sigma_m[a];
    }
  }
  row.filtered_valid = r.report.filtered_valid;
  // The estimate is written whenever the filter has one (valid or over the
  // alert limit); filt_valid says which.
  if (r.report.filtered_valid || r.report.filtered_pl_m.maxCoeff() > 0.0) {
    for (int a = 0; a < 3; ++a) {
      row.filt_m[a] = r.report.filtered_m[a];
      row.filt_sigma_m[a] = r.report.filtered_sigma_m[a];
    }
  }
  row.latency_s = static_cast<double>(r.report.latency_ns) * 1e-9;
  char reasons[128];
  row.integrity = integrity::describe(r.report.integrity, reasons, sizeof reasons);
  row.pl_valid = r.report.raw_pl_m.maxCoeff() > 0.0;
  row.have_filt_pl = r.report.filtered_pl_m.maxCoeff() > 0.0;
  for (int a = 0; a < 3; ++a) {
    row.pl_m[a] = r.report.raw_pl_m[a];
    row.filt_pl_m[a] = r.report.filtered_pl_m[a];
  }
  row.appearance_zncc = static_cast<double>(pr.appearance_zncc);
  fill_outline(pr, row);
  row.rim_scale_error = static_cast<double>(pr.rim_scale_error);
  row.centre_ratio_error = static_cast<double>(pr.centre_ratio_error);
  row.inclination_deg = static_cast<double>(pr.inclination_deg);
  ctx.rows->push_back(row);
  if (*ctx.progress) (*ctx.progress)(r.frame_sequence);
}

// ---------------------------------------------------------------- staging ----

std::vector<std::string> pgm_files(const std::string& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  // Every *.pgm entry, whatever it is: a FIFO or a dangling link among the
  // frames must be refused by the check, not skipped.
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 4 && n.compare(n.size() - 4, 4, ".pgm") == 0) v.push_back(e.path().string());
  }
  if (ec) throw InputError(dir + ": cannot read the directory: " + ec.message());
  std::sort(v.begin(), v.end());
  return v;
}

std::string pick(const std::string& given, const std::string& dir, const char* name) {
  if (!given.empty()) return given;
  return dir.empty() ? std::string() : dir + "/" + name;
}

// An asset the staged scenario links to: given, or the input directory's.
std::string asset(const std::string& given, const std::string& dir, const char* name,
                  const char* what) {
  std::string p = pick(given, dir, name);
  if (p.empty()) throw InputError(std::string("no ") + what + " given (--calib, --mask, --templates)");
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(p + ": " + what + " not found");
  return p;
}

// The staged `link` (written by this run) points at the user's `target`.
void link_to(const std::string& target, const std::string& link) {
  std::error_code ec;
  fs::create_symlink(fs::absolute(target), link, ec);
  if (ec) throw InputError(link + ": cannot link to " + target + ": " + ec.message());
}

void stop_point(const std::string& what) {
  if (app::Firmware::stop_requested()) throw Interrupted("interrupted while " + what);
}

// The drogue is "in view" when the truth says its centre is visible and the
// share of it inside the image is at least the tracker's thrC.
bool in_view(const FrameRow& r, double thr_c) {
  return r.truth_valid && r.centre_visible != 0 && r.frac_inside >= thr_c;
}

}  // namespace

// ---------------------------------------------------------------- public ----

void check_pgm(const std::string& path, int width, int height) {
  io::ErrorText err;
  io::PgmHeader hd;
  if (io::read_pgm_header(path.c_str(), hd, err) != io::PgmStatus::Ok) throw InputError(err.c_str());
  if (hd.width != width || hd.height != height) {
    throw InputError(path + ": frame is " + std::to_string(hd.width) + "x" +
                     std::to_string(hd.height) + ", the configuration says " +
                     std::to_string(width) + "x" + std::to_string(height));
  }
}

bool yuyv_like(const std::uint8_t* bytes, std::size_t n) {
  if (n < 3) return false;
  std::uint64_t d1 = 0;
  std::uint64_t d2 = 0;
  for (std::size_t j = 0; j + 2 < n; ++j) {
    d1 += static_cast<std::uint64_t>(std::abs(int{bytes[j + 1]} - int{bytes[j]}));
    d2 += static_cast<std::uint64_t>(std::abs(int{bytes[j + 2]} - int{bytes[j]}));
  }
  const double m1 = static_cast<double>(d1) / static_cast<double>(n - 2);
  const double m2 = static_cast<double>(d2) / static_cast<double>(n - 2);
  return m1 > 8.0 && m1 > 2.0 * m2;
}

std::uint32_t check_raw(const std::string& raw_file, int width, int height, bool yuyv_check) {
  if (width <= 0) throw InputError(raw_file + ": --width is missing");
  if (height <= 0) throw InputError(raw_file + ": --height is missing");
  std::error_code ec;
  if (!fs::is_regular_file(raw_file, ec)) {
    throw InputError(raw_file + (fs::exists(raw_file, ec) ? ": not a regular file (a raw recording "
                                                            "must be a file)"
                                                          : ": cannot open: no such file"));
  }
  const auto size = fs::file_size(raw_file, ec);
  if (ec) throw InputError(raw_file + ": cannot open: " + ec.message());
  const std::size_t frame = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (size == 0 || size % frame != 0) {
    char b[320];
    (void)std::snprintf(b, sizeof b,
                        ": %zu bytes is not a multiple of one %dx%d Y8 frame (%zu bytes; %.3f "
                        "frames): wrong --width/--height, not GREY/Y8, or a cut recording",
                        static_cast<std::size_t>(size), width, height, frame,
                        static_cast<double>(size) / static_cast<double>(frame));
    throw InputError(raw_file + b);
  }
  const auto n = static_cast<std::uint32_t>(size / frame);
  if (yuyv_check) {
    // The first frames (up to 4), read as one byte stream.
    const std::size_t sample = frame * std::min<std::size_t>(n, 4);
    std::vector<std::uint8_t> buf(sample);
    std::ifstream in(raw_file, std::ios::binary);
    in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(sample));
    if (!in) throw InputError(raw_file + ": read error");
    if (yuyv_like(buf.data(), buf.size())) {
      throw InputError(
          raw_file + ": looks like YUYV, not GREY/Y8 (every other byte differs from its "
                     "neighbours like chroma from luma; YUYV is 2 bytes a pixel, so these " +
          std::to_string(n) + " 'frames' would be " + std::to_string(n / 2) +
          " YUYV frames played as twice as many garbage ones): record with pixelformat=GREY, or give --assume-grey if it is grey");
    }
  }
  return n;
}

std::uint32_t convert_raw(const std::string& raw_file, int width, int height,
                          const std::string& dir, bool yuyv_check,
                          const std::function<void(const std::string&)>& before_write) {
  const std::uint32_t n = check_raw(raw_file, width, height, yuyv_check);
  const std::size_t frame = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  fs::create_directories(dir + "/frames");
  std::ifstream in(raw_file, std::ios::binary);
  std::vector<std::uint8_t> buf(frame);
  for (std::uint32_t k = 0; k < n; ++k) {
    if (app::Firmware::stop_requested()) throw Interrupted("interrupted while cutting " + raw_file);
    in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(frame));
    if (!in) throw InputError(raw_file + ": read error at frame " + std::to_string(k));
    const std::string rel = "frames/" + frame_name(k);
    if (before_write) before_write(rel);
    write_frame(std::string(dir).append("/").append(rel), buf.data(), width, height);
  }
  return n;
}

std::vector<FrameRow> run_firmware(const std::string& scenario_dir, const std::string& config,
                                   const std::string& can_log, bool count_compute,
                                   const std::function<void(std::uint32_t)>& progress) {
  app::Options o;
  o.scenario = scenario_dir.c_str();
  o.config = config.empty() ? nullptr : config.c_str();
  o.can_log = can_log.c_str();
  o.lockstep = true;
  o.lockstep_counts_compute = count_compute;
  o.quiet = true;
  const auto host = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware& fw = host->firmware;
  io::ErrorText err;
  if (!fw.init(o, err)) throw InputError(err.c_str());
  // Frame rate for the row times: the firmware's own configuration.
  config::Config cfg;
  const std::string cpath =
      config.empty() ? std::string(AARVIS_SOURCE_DIR) + "/bsp/host-sim/config.toml" : config;
  const auto text = std::make_unique<config::ConfigText>();  // 64 KiB: not on the stack
  if (!config::load(cpath.c_str(), scenario_dir.c_str(), *text, cfg, err)) {
    throw InputError(err.c_str());
  }
  std::vector<FrameRow> rows;
  ObserverContext ctx;
  ctx.fw = &fw;
  ctx.rows = &rows;
  ctx.rate_hz = cfg.camera.frame_rate_hz;
  ctx.progress = &progress;
  fw.set_observer(observe, &ctx);
  fw.run_loop();
  fw.set_observer(nullptr, nullptr);
  // A CAN log that lost lines is not a result (issue 19 item 2): the count named.
  if (!host->board.outputs_complete(err)) throw InputError(err.c_str());
  return rows;
}

std::string not_processed_text(const Summary& s) {
  std::string t;
  auto part = [&t](std::uint32_t n, const char* what) {
    if (n > 0) t += (t.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  part(s.unusable, "unusable (nearly all black or saturated)");
  part(s.frozen, "frozen (the last frame's image again)");
  part(s.moved, "moved (the probe outline is not where it was learned)");
  part(s.stale, "stale");
  part(s.standby, "in standby");
  part(s.not_delivered, "not delivered by the camera");
  part(s.not_reached, "not reached (interrupted)");
  return t;
}

std::string format_summary(const Summary& s) {
  std::ostringstream o;
  char b[256];
  if (s.interrupted) {
    o << "INTERRUPTED (stopped by a signal): " << s.not_reached << " of " << s.frames
      << " frames not reached; the numbers cover the frames played\n";
  }
  o << "frames " << s.frames << ", processed " << s.processed << ", valid " << s.valid << ", lost "
    << s.lost;
  if (s.have_truth) o << " (" << s.lost_in_view << " lost while the drogue was in view)";
  if (s.processed != s.frames) o << "\nnot processed " << s.frames - s.processed << ": " << not_processed_text(s);
  o << "\ndetections " << s.detections << ", track losses " << s.track_losses << "\n";
  o << "probe outline: " << s.probe_outline << " (frames moved " << s.moved
    << ", refused while learning " << s.outline_learning << ")\n";
  if (s.have_truth && s.rmse_samples > 0) {
    (void)std::snprintf(b, sizeof b,
                        "RMSE raw vs truth (%u valid frames): x %.2f  y %.2f  z %.2f cm\n",
                        s.rmse_samples, 100 * s.rmse_m[0], 100 * s.rmse_m[1], 100 * s.rmse_m[2]);
    o << b;
    (void)std::snprintf(
        b, sizeof b, "RMSE filtered vs truth at send time (%u frames): x %.2f  y %.2f  z %.2f cm\n",
        s.rmse_filtered_samples, 100 * s.rmse_filtered_m[0], 100 * s.rmse_filtered_m[1],
        100 * s.rmse_filtered_m[2]);
    o << b;
    (void)std::snprintf(b, sizeof b, "worst error while valid: %.2f cm at frame %u\n",
                        100 * s.worst_error_m, s.worst_frame);
    o << b << format_integrity(s.integrity) << "\n" << format_output_integrity(s.output) << "\n";
  } else {
    o << "RMSE: no truth.csv, or no valid output\n";
  }
  o << "loss spells " << s.spells.size();
  for (const LossSpell& l : s.spells) {
    (void)std::snprintf(b, sizeof b, "\n  from frame %u: %u frames (%u in view), %s %.3f s",
                        l.first_frame, l.frames, l.frames_in_view,
                        l.recovered ? "recovered after" : "not recovered,", l.recovery_s);
    o << b;
  }
  o << "\n";
  return o.str();
}

namespace {

// ---------------------------------------------------------------- run steps ----

// The user's path for every staged one in a message.
std::string unstaged(std::string msg, const Staged& st) {
  for (const auto& a : st.aliases) {
    for (std::size_t at = msg.find(a.first); at != std::string::npos;
         at = msg.find(a.first, at + a.second.size())) {
      msg.replace(at, a.first.size(), a.second);
    }
  }
  return msg;
}

// Reads and checks everything before anything is written: the configuration
// (it decides the frame size and rate; the firmware checks the same file
// again at init), the frames, the assets.
void check_input(const Options& opt, const std::string& out, Staged& st, Summary& s) {
  std::error_code ec;
  st.config_path = opt.config.empty()
                       ? std::string(AARVIS_SOURCE_DIR) + "/bsp/host-sim/config.toml"
                       : opt.config;
  io::ErrorText err;
  const std::string staged = out + "/scenario";
  const auto text = std::make_unique<config::ConfigText>();  // 64 KiB: not on the stack
  if (!config::load(st.config_path.c_str(), staged.c_str(), *text, st.cfg, err)) {
    throw InputError(err.c_str());
  }
  const int w = st.cfg.camera.width;
  const int h = st.cfg.camera.height;
  s.rate_hz = st.cfg.camera.frame_rate_hz;
  s.config = st.config_path;
  st.scenario = opt.input;
  st.asset_dir = opt.input;
  const bool overrides =
      !opt.calib.empty() || !opt.mask.empty() || !opt.templates.empty() || !opt.truth.empty();
  if (!opt.raw_file.empty()) {
    const std::string& raw = opt.raw_file;
    const std::string says = st.config_path + " says camera ";
    if (opt.raw_rate_hz <= 0) throw InputError(raw + ": --rate is missing");
    if (std::fabs(opt.raw_rate_hz - s.rate_hz) > 1e-6) {
      throw InputError(raw + ": recorded at " + fmt("%g", opt.raw_rate_hz) + " Hz, but " +
                       st.config_path + " says camera.frame_rate_hz = " + fmt("%g", s.rate_hz) +
                       " (replay with a configuration of the recording's rate)");
    }
    if (opt.raw_width <= 0) {
      throw InputError(raw + ": --width is missing (" + says + std::to_string(w) + "x" +
                       std::to_string(h) + ")");
    }
    if (opt.raw_height <= 0) {
      throw InputError(raw + ": --height is missing (" + says + std::to_string(w) + "x" +
                       std::to_string(h) + ")");
    }
    if (opt.raw_width != w || opt.raw_height != h) {
      throw InputError(raw + ": --width/--height " + std::to_string(opt.raw_width) + "x" +
                       std::to_string(opt.raw_height) + ", but " + says + std::to_string(w) +
                       "x" + std::to_string(h));
    }
    s.frames = check_raw(raw, w, h, opt.yuyv_check);
    st.staged = true;
  } else {
    if (opt.input.empty()) throw InputError("no input: give a frame directory or --raw FILE");
    if (!fs::is_directory(opt.input, ec)) throw InputError(opt.input + ": not a directory");
    if (fs::is_directory(opt.input + "/frames", ec)) {
      // A scenario directory: frames/000000.pgm ... (the camera's own check).
      if (!hal::sim::check_scenario_frames(opt.input, w, h, st.frames, err)) {
        throw InputError(err.c_str());
      }
    } else {
      // A plain folder of PGM frames, in name order.
      st.frames = pgm_files(opt.input);
      if (st.frames.empty()) throw InputError(opt.input + ": no .pgm frames");
      for (const std::string& f : st.frames) {
        stop_point("checking the frames");
        check_pgm(f, w, h);
      }
      st.staged = true;
    }
    st.staged = st.staged || overrides;
    s.frames = static_cast<std::uint32_t>(st.frames.size());
  }
  if (st.staged) {
    st.scenario = staged;
    st.calib = asset(opt.calib, st.asset_dir, "calib.yaml", "calibration");
    st.mask = asset(opt.mask, st.asset_dir, "probe_mask.pgm", "probe mask");
    st.templates = asset(opt.templates, st.asset_dir, "templates", "template directory");
  }
  s.scenario_dir = st.scenario;
}

// Writes OUT/scenario, the scenario the host-sim camera plays: frames cut
// from the raw stream or linked to the user's, assets linked.
void stage(const Options& opt, OutDir& out, Staged& st) {
  if (!st.staged) return;
  const int w = st.cfg.camera.width;
  const int h = st.cfg.camera.height;
  out.add_dir("scenario/frames");
  if (!opt.raw_file.empty()) {
    (void)convert_raw(opt.raw_file, w, h, out.path("scenario"), opt.yuyv_check,
                      [&out](const std::string& rel) { (void)out.add("scenario/" + rel); });
  } else {
    for (std::size_t k = 0; k < st.frames.size(); ++k) {
      stop_point("staging the frames");
      link_to(st.frames[k], out.add("scenario/frames/" + frame_name(static_cast<std::uint32_t>(k))));
    }
  }
  const std::pair<const std::string*, const char*> assets[] = {
      {&st.calib, "calib.yaml"}, {&st.mask, "probe_mask.pgm"}, {&st.templates, "templates"}};
  for (const auto& a : assets) {
    const std::string link = out.add(std::string("scenario/") + a.second);
    link_to(*a.first, link);
    st.aliases.emplace_back(link, *a.first);
  }
}

// truth.csv (given, or the input directory's); whether it has rows.
bool read_truth(const Options& opt, const std::string& asset_dir, sim::TruthTable& truth) {
  std::string truth_path = pick(opt.truth, asset_dir, "truth.csv");
  if (!truth_path.empty() && (is_file(truth_path) || !opt.truth.empty())) {
    io::ErrorText terr;
    const sim::TruthLoad status =
        truth.read(truth_path.c_str(), terr, {kTruthU, kTruthV, kTruthInside, kTruthCentre});
    if (status == sim::TruthLoad::Error) throw InputError(terr.c_str());
    if (!truth.has_frames()) throw InputError(truth_path + ":1: no column 'frame' in the header");
    return status == sim::TruthLoad::Ok;
  }
  return false;
}

// The flight firmware, lock-step, on the staged scenario: one row per frame.
// The flight firmware, lock-step, on the scenario: the rows its cycles saw.
std::vector<FrameRow> play(const Options& opt, const Staged& st, OutDir& out,
                           std::uint32_t total) {
  auto last = std::chrono::steady_clock::now();
  std::function<void(std::uint32_t)> progress;
  if (opt.progress) {
    progress = [&](std::uint32_t k) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::milliseconds(500) && k + 1 != total) return;
      last = now;
      (void)std::fprintf(stderr, "\raarvis-replay: frame %u/%u (%.0f %%)", k + 1, total,
                         100.0 * (k + 1) / std::max<std::uint32_t>(total, 1));
      (void)std::fflush(stderr);
    };
  }
  stop_point("staging");
  std::vector<FrameRow> rows;
  try {
    rows = run_firmware(st.scenario, opt.config, out.add("replay.candump.log"), opt.count_compute,
                        progress);
  } catch (const InputError& e) {
    throw InputError(unstaged(e.what(), st));
  }
  if (opt.progress) (void)std::fprintf(stderr, "\n");
  return rows;
}

// One row per input frame: the rows the cycles saw, and for every other
// frame one that says why it has no measurement.
std::vector<FrameRow> all_rows(std::vector<FrameRow>& seen, std::uint32_t frames,
                               bool interrupted, double rate_hz) {
  std::vector<FrameRow> all(frames);
  std::vector<bool> have(frames, false);
  std::uint32_t last = 0;
  for (FrameRow& r : seen) {
    if (r.frame >= frames || have[r.frame]) continue;
    have[r.frame] = true;
    last = std::max(last, r.frame);
    all[r.frame] = std::move(r);
  }
  const bool any = std::find(have.begin(), have.end(), true) != have.end();
  for (std::uint32_t k = 0; k < frames; ++k) {
    if (have[k]) continue;
    FrameRow& r = all[k];
    r.frame = k;
    r.t_s = static_cast<double>(k) / rate_hz;
    r.status = interrupted && (!any || k > last) ? kStatusInterrupted : kStatusNotDelivered;
  }
  return all;
}

// Truth per row, and the summary: counts, RMSE against truth, loss spells.
void summarise(std::vector<FrameRow>& rows, const sim::TruthTable& truth, double thr_c,
               Summary& s) {
  double sq[3] = {}, sqf[3] = {};
  bool prev_valid = true;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    FrameRow& r = rows[i];
    std::uint32_t k = 0;
    if (s.have_truth && truth.find_frame(r.frame, k) && truth.row(k, r.truth_m)) {
      r.truth_valid = true;
      r.truth_uv[0] = truth_value(truth, k, kTruthU, 0.0);
      r.truth_uv[1] = truth_value(truth, k, kTruthV, 0.0);
      r.frac_inside = truth_value(truth, k, kTruthInside, 1.0);
      r.centre_visible = truth_value(truth, k, kTruthCentre, 1.0) != 0.0 ? 1 : 0;
    }
    if (r.status != kStatusProcessed) {
      // No measurement: counted by why; loss spells are over processed frames.
      if (r.status == kStatusUnusable) ++s.unusable;
      if (r.status == kStatusFrozen) ++s.frozen;
      if (r.status == kStatusMoved) ++s.moved;
      if (r.status == kStatusStale) ++s.stale;
      if (r.status == kStatusStandby) ++s.standby;
      if (r.status == kStatusNotDelivered) ++s.not_delivered;
      if (r.status == kStatusInterrupted) ++s.not_reached;
      continue;
    }
    ++s.processed;
    s.probe_outline = r.probe_outline;
    if (r.probe_outline == "learning") ++s.outline_learning;
    if (r.ran == "detect" && r.roi_valid) ++s.detections;
    if (r.ran == "track" && !r.roi_valid) ++s.track_losses;
    if (r.raw_valid) {
      ++s.valid;
      if (r.truth_valid) {
        double e2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double e = r.raw_m[a] - r.truth_m[a];
          sq[a] += e * e;
          e2 += e * e;
        }
        ++s.rmse_samples;
        if (std::sqrt(e2) > s.worst_error_m) {
          s.worst_error_m = std::sqrt(e2);
          s.worst_frame = r.frame;
        }
      }
      if (!prev_valid && !s.spells.empty()) {
        LossSpell& l = s.spells.back();
        l.recovered = true;
        l.recovery_s = (r.t_s - static_cast<double>(l.first_frame) / s.rate_hz);
      }
    } else {
      ++s.lost;
      if (in_view(r, thr_c)) ++s.lost_in_view;
      if (prev_valid) {
        LossSpell l;
        l.first_frame = r.frame;
        s.spells.push_back(l);
      }
      LossSpell& l = s.spells.back();
      ++l.frames;
      if (in_view(r, thr_c)) ++l.frames_in_view;
      l.recovery_s = r.t_s - static_cast<double>(l.first_frame) / s.rate_hz + 1.0 / s.rate_hz;
    }
    prev_valid = r.raw_valid;
    double tf[3];
    if (s.have_truth && truth.at_time(r.t_s + r.latency_s, tf)) {
      r.truth_send_valid = true;
      for (int a = 0; a < 3; ++a) r.truth_send_m[a] = tf[a];
    }
    if (r.filtered_valid && r.truth_send_valid) {
      for (int a = 0; a < 3; ++a) {
        const double e = r.filt_m[a] - tf[a];
        sqf[a] += e * e;
      }
      ++s.rmse_filtered_samples;
    }
  }
  for (int a = 0; a < 3; ++a) {
    s.rmse_m[a] = s.rmse_samples > 0 ? std::sqrt(sq[a] / s.rmse_samples) : 0.0;
    s.rmse_filtered_m[a] =
        s.rmse_filtered_samples > 0 ? std::sqrt(sqf[a] / s.rmse_filtered_samples) : 0.0;
  }
}

}  // namespace

Result run(const Options& opt) {
  Result res;
  // The output folder holds this run only (out_dir.hpp): the previous run's
  // files go first, and a run that fails removes its own.
  OutDir out(opt.out_dir,
             {opt.input, opt.raw_file, opt.calib, opt.mask, opt.templates, opt.truth, opt.config});
  out.begin();
  Staged st;
  sim::TruthTable truth;
  try {
    Summary& s = res.summary;
    check_input(opt, out.dir(), st, s);
    s.have_truth = read_truth(opt, st.asset_dir, truth);
    stage(opt, out, st);
    std::vector<FrameRow> seen = play(opt, st, out, s.frames);
    s.interrupted = app::Firmware::stop_requested();
    res.rows = all_rows(seen, s.frames, s.interrupted, s.rate_hz);
    summarise(res.rows, truth, st.cfg.tracker.thr_c_percent / 100.0, s);
    if (s.have_truth) {
      s.integrity = count_integrity(res.rows, st.cfg.integrity.alert_limit_m);
      s.output = count_output_integrity(res.rows, st.cfg.integrity.alert_limit_m);
    }
    write_csv(res.rows, out.temp_path("frames.csv"));
    out.commit("frames.csv");
    if (!opt.pictures) return res;

    std::vector<std::string> notes;
    const Overlays overlays = write_overlays(opt, st, out, res, notes);
    write_plots(out, st.cfg, res, notes);
    write_report(opt, st, out.temp_path("report.md"), s, overlays, notes);
    out.commit("report.md");
  } catch (...) {
    out.discard();  // a failed run leaves nothing that looks like a result
    throw;
  }
  return res;
}

}  // namespace aarvis::replay
