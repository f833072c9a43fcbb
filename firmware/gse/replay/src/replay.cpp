#include "replay.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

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
#include "png_writer.hpp"

#ifndef AARVIS_SOURCE_DIR
#define AARVIS_SOURCE_DIR "."
#endif

extern "C" char** environ;  // NOLINT(readability-redundant-declaration)

namespace aarvis::replay {

namespace fs = std::filesystem;

namespace {

std::string frame_name(std::uint32_t k) {
  char b[32];
  (void)std::snprintf(b, sizeof b, "%06u.pgm", k);
  return b;
}

bool is_file(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// ---------------------------------------------------------------- PGM ----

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
    case executive::FrameCondition::Stale:
      return kStatusStale;
    case executive::FrameCondition::Repeated:
    case executive::FrameCondition::Missing:
      break;
  }
  return nullptr;
}

void observe(const executive::CycleRecord& r, void* c) {
  auto& ctx = *static_cast<ObserverContext*>(c);
  const bool fresh = r.frame == executive::FrameCondition::Fresh;
  const char* why = unprocessed_status(r);
  if (!fresh && why == nullptr) return;  // no new frame this cycle
  const pipeline::PipelineReport& pr = ctx.fw->pipeline_report();
  if (fresh && why == nullptr && !pr.processed) why = kStatusStandby;
  FrameRow row;
  row.frame = r.frame_sequence;
  row.t_s = static_cast<double>(r.frame_sequence) / ctx.rate_hz;
  row.cycle = r.report.cycle;
  row.state = state_name(r.report.state);
  if (why != nullptr) {
    row.status = why;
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
  if (r.report.filtered_valid) {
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
  row.rim_scale_error = static_cast<double>(pr.rim_scale_error);
  ctx.rows->push_back(row);
  if (*ctx.progress) (*ctx.progress)(r.frame_sequence);
}

// ---------------------------------------------------------------- staging ----

std::vector<std::string> pgm_files(const std::string& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() || e.is_symlink()) {
      const std::string n = e.path().filename().string();
      if (n.size() > 4 && n.compare(n.size() - 4, 4, ".pgm") == 0) v.push_back(e.path().string());
    }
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
  const std::string p = pick(given, dir, name);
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

void run_gnuplot(const std::string& script, std::vector<std::string>& notes) {
  std::string exe = "gnuplot";
  std::string arg = script;
  char* args[] = {exe.data(), arg.data(), nullptr};
  pid_t pid = 0;
  if (::posix_spawnp(&pid, "gnuplot", nullptr, nullptr, args, environ) != 0) {
    notes.push_back(
        "gnuplot not found: plots skipped (toolchains/bootstrap-debian12.sh "
        "installs gnuplot-nox)");
    return;
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    notes.push_back("gnuplot " + script + " failed");
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  (void)std::snprintf(b, sizeof b, f, v);
  return b;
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
    write_frame(dir + "/" + rel, buf.data(), width, height);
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
  return rows;
}

std::string not_processed_text(const Summary& s) {
  std::string t;
  auto part = [&t](std::uint32_t n, const char* what) {
    if (n > 0) t += (t.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  part(s.unusable, "unusable (nearly all black or saturated)");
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
    o << b;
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

// What check_input found, and what stage() made of it.
struct Staged {
  std::string config_path;  // the configuration the firmware runs with
  config::Config cfg;       // ... read here for the frame size, rate, thresholds
  std::string scenario;     // the directory the firmware plays
  std::string asset_dir;  // where calib.yaml, probe_mask.pgm, templates/, truth.csv are looked for
  bool staged = false;    // played from OUT/scenario (raw input, a plain folder, or assets given)
  std::vector<std::string> frames;  // the user's frames in play order (folder input)
  std::string calib, mask, templates;  // the assets the staged scenario links to
  // Staged path -> the user's path, so that a firmware message names what
  // the user gave, not the link.
  std::vector<std::pair<std::string, std::string>> aliases;
};

using Overlays = std::vector<std::pair<std::string, std::string>>;  // file, caption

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
      if (r.status == kStatusStale) ++s.stale;
      if (r.status == kStatusStandby) ++s.standby;
      if (r.status == kStatusNotDelivered) ++s.not_delivered;
      if (r.status == kStatusInterrupted) ++s.not_reached;
      continue;
    }
    ++s.processed;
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
    if (r.filtered_valid && s.have_truth && truth.at_time(r.t_s + r.latency_s, tf)) {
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

// Overlays: every Nth frame and every state change.
Overlays write_overlays(const Options& opt, const Staged& st, OutDir& out, Result& res,
                        std::vector<std::string>& notes) {
  const std::string& scenario = st.scenario;
  const int w = st.cfg.camera.width;
  const int h = st.cfg.camera.height;
  out.add_dir("overlays");
  Overlays overlays;
  const FrameRow* prev = nullptr;  // the previous processed frame
  for (const FrameRow& r : res.rows) {
    if (r.status != kStatusProcessed) continue;
    const bool change = prev != nullptr && (prev->state != r.state || prev->ran != r.ran);
    prev = &r;
    const bool nth =
        opt.overlay_every > 0 && r.frame % static_cast<std::uint32_t>(opt.overlay_every) == 0;
    if (!(change || nth)) continue;
    if (static_cast<int>(overlays.size()) >= opt.max_overlays) {
      notes.push_back("overlay cap (" + std::to_string(opt.max_overlays) + ") reached at frame " +
                      std::to_string(r.frame));
      break;
    }
    const std::vector<std::uint8_t> px =
        read_frame(scenario + "/frames/" + frame_name(r.frame), w, h);
    Overlay ov(px.data(), w, h);
    const Colour box = r.ran == "track" ? Colour::Green : Colour::Yellow;
    if (r.roi_valid) {
      ov.rect(r.roi[0], r.roi[1], r.roi[2], r.roi[3], box);
      ov.cross(r.roi[0] + 0.5 * r.roi[2], r.roi[1] + 0.5 * r.roi[3], 12, box);
    }
    if (r.truth_valid) ov.cross(r.truth_uv[0] + 0.5, r.truth_uv[1] + 0.5, 6, Colour::Red);
    char name[96];
    (void)std::snprintf(name, sizeof name, "overlays/%06u_%s_%s.png", r.frame, r.ran.c_str(),
                        r.state.c_str());
    ov.write_png(out.add(name));
    res.pictures.emplace_back(name);
    char cap[96];
    (void)std::snprintf(cap, sizeof cap, "frame %u, t %.2f s, %s, %s%s", r.frame, r.t_s,
                        r.ran.c_str(), r.state.c_str(), change ? " (state change)" : "");
    overlays.emplace_back(name, cap);
  }
  return overlays;
}

// Plot data (NaN where undefined), gnuplot scripts and their pictures.
void write_plots(OutDir& out, const config::Config& cfg, Result& res,
                 std::vector<std::string>& notes) {
  const Summary& s = res.summary;
  const std::string abs_out = fs::absolute(out.dir()).string();
  for (const char* f : {"plot.dat", "criteria.gp", "position.gp", "criteria.png", "position.png"}) {
    (void)out.add(f);  // listed before gnuplot writes the pictures
  }
  {
    std::ofstream d(out.path("plot.dat"));
    d << "# t frame L mae_coarse jump_xy jump_w inside raw_x raw_y raw_z filt_x filt_y filt_z "
         "true_x true_y true_z\n";
    auto v = [](bool ok, double x) { return ok ? fmt("%.9g", x) : std::string("NaN"); };
    for (const FrameRow& r : res.rows) {
      if (r.status != kStatusProcessed) continue;
      const bool tr = r.ran == "track";
      d << v(true, r.t_s) << ' ' << r.frame << ' ' << r.lost_flag << ' ' << v(tr, r.mae_coarse)
        << ' ' << v(tr, r.jump_xy_px) << ' ' << v(tr, r.jump_w_px) << ' '
        << v(tr, r.inside_percent);
      for (double x : r.raw_m) d << ' ' << v(r.raw_valid, x);
      for (double x : r.filt_m) d << ' ' << v(r.filtered_valid, x);
      for (double x : r.truth_m) d << ' ' << v(r.truth_valid, x);
      d << '\n';
    }
  }
  const std::string dat = "'" + abs_out + "/plot.dat'";
  {
    std::ofstream g(out.path("criteria.gp"));
    g << "set terminal pngcairo size 1100,1000 font ',9'\n"
      << "set output '" << abs_out << "/criteria.png'\n"
      << "set datafile missing 'NaN'\nset grid\nset key right top\n"
      << "set multiplot layout 4,1 title 'Switching criteria (tracked frames) and L'\n"
      << "set ylabel 'MAE^{jmax} (grey levels)'\n"
      << "plot " << dat << " u 1:4 w l lw 1.5 t 'MAE, coarsest level', " << cfg.tracker.thr_a
      << " w l dt 2 lw 2 lc rgb 'red' t 'thrA'\n"
      << "set ylabel 'ROI change (px)'\n"
      << "plot " << dat << " u 1:5 w l lw 1.5 t 'max(|dx|,|dy|)', " << dat
      << " u 1:6 w l lw 1.5 t '|d width|', " << cfg.tracker.thr_b_xy_px
      << " w l dt 2 lw 2 lc rgb 'red' t 'thrB (x/y)', " << cfg.tracker.thr_b_width_px
      << " w l dt 3 lw 2 lc rgb 'orange' t 'thrB (width)'\n"
      << "set ylabel 'template pixels used (%)'\nset yrange [0:105]\n"
      << "plot " << dat << " u 1:7 w l lw 1.5 t 'in image, outside P', "
      << cfg.tracker.thr_c_percent << " w l dt 2 lw 2 lc rgb 'red' t 'thrC'\n"
      << "set ylabel 'L'\nset yrange [-0.1:1.1]\nset xlabel 't (s)'\n"
      << "plot " << dat << " u 1:3 w steps lw 2 lc rgb 'black' t 'L (1 = drogue not found)'\n"
      << "unset multiplot\n";
  }
  {
    std::ofstream g(out.path("position.gp"));
    g << "set terminal pngcairo size 1100,1000 font ',9'\n"
      << "set output '" << abs_out << "/position.png'\n"
      << "set datafile missing 'NaN'\nset grid\nset key right top\n";
    int obj = 1;
    for (const LossSpell& l : s.spells) {
      if (obj > 1000) break;
      const double t0 = static_cast<double>(l.first_frame) / s.rate_hz;
      const double t1 = t0 + static_cast<double>(l.frames) / s.rate_hz;
      g << "set object " << obj++ << " rect from " << fmt("%.6f", t0) << ", graph 0 to "
        << fmt("%.6f", t1) << ", graph 1 behind fc rgb '#ffc8c8' fs solid 0.6 noborder\n";
    }
    g << "set multiplot layout 3,1 title 'Estimated vs true drogue position, probe frame (shaded: "
         "no valid output)'\n";
    const char* axis[3] = {"X (forward)", "Y (right)", "Z (down)"};
    for (int a = 0; a < 3; ++a) {
      if (a == 2) g << "set xlabel 't (s)'\n";
      g << "set ylabel '" << axis[a] << " (m)'\n"
        << "plot " << dat << " u 1:" << 14 + a << " w l lw 2 lc rgb 'black' t 'truth', " << dat
        << " u 1:" << 8 + a << " w p pt 7 ps 0.3 lc rgb '#1f77b4' t 'raw (vision)', " << dat
        << " u 1:" << 11 + a << " w l lw 1 lc rgb '#2ca02c' t 'filtered'\n";
    }
    g << "unset multiplot\n";
  }
  run_gnuplot(out.path("criteria.gp"), notes);
  run_gnuplot(out.path("position.gp"), notes);
  for (const char* p : {"criteria.png", "position.png"}) {
    if (is_file(out.path(p))) res.pictures.emplace_back(p);
  }
}

// report.md, and the notes on stderr.
void write_report(const Options& opt, const Staged& st, const std::string& path, const Summary& s,
                  const Overlays& overlays, const std::vector<std::string>& notes) {
  const std::string& scenario = st.scenario;
  const std::string& config_path = st.config_path;
  std::ofstream md(path);
  md << "# aarvis-replay report\n\n";
  if (s.interrupted) {
    md << "**INTERRUPTED**: the run was stopped by a signal; " << s.not_reached << " of "
       << s.frames << " frames were not reached (status `interrupted` in frames.csv). "
       << "Every number below covers the frames played only.\n\n";
  }
  md << "| | |\n|---|---|\n"
     << "| sequence | `" << (opt.raw_file.empty() ? opt.input : opt.raw_file) << "` |\n"
     << "| played as | `" << scenario << "` |\n"
     << "| configuration | `" << config_path << "` |\n"
     << "| frames | " << s.frames << " at " << fmt("%g", s.rate_hz) << " Hz |\n"
     << "| processed | " << s.processed << " |\n"
     << "| not processed | " << s.frames - s.processed
     << (s.processed == s.frames ? std::string() : " (" + not_processed_text(s) + ")") << " |\n"
     << "| valid output | " << s.valid << " |\n"
     << "| lost (no valid output) | " << s.lost << " |\n";
  if (s.have_truth) {
    md << "| lost while the drogue was in view | " << s.lost_in_view
       << " (truth: centre_visible = 1 and frac_inside >= thrC) |\n"
       << "| RMSE raw vs truth, valid frames (" << s.rmse_samples << ") | x "
       << fmt("%.2f", 100 * s.rmse_m[0]) << " cm, y " << fmt("%.2f", 100 * s.rmse_m[1]) << " cm, z "
       << fmt("%.2f", 100 * s.rmse_m[2]) << " cm |\n"
       << "| RMSE filtered vs truth at send time (" << s.rmse_filtered_samples << ") | x "
       << fmt("%.2f", 100 * s.rmse_filtered_m[0]) << " cm, y "
       << fmt("%.2f", 100 * s.rmse_filtered_m[1]) << " cm, z "
       << fmt("%.2f", 100 * s.rmse_filtered_m[2]) << " cm |\n"
       << "| worst error while valid | " << fmt("%.2f", 100 * s.worst_error_m) << " cm (frame "
       << s.worst_frame << ") |\n";
  } else {
    md << "| truth | none given: no RMSE |\n";
  }
  md << "| detections / track losses | " << s.detections << " / " << s.track_losses << " |\n\n";
  md << "## Loss spells and recovery\n\n";
  if (s.spells.empty()) {
    md << "None: every processed frame gave a valid output.\n";
  } else {
    md << "| first lost frame | t (s) | frames | in view | recovery (s) |\n|---|---|---|---|---|\n";
    for (const LossSpell& l : s.spells) {
      md << "| " << l.first_frame << " | " << fmt("%.3f", l.first_frame / s.rate_hz) << " | "
         << l.frames << " | " << l.frames_in_view << " | "
         << (l.recovered ? fmt("%.3f", l.recovery_s) : std::string("not recovered")) << " |\n";
    }
  }
  md << "\n## Switching criteria and L (cf. paper figs. 16, 19)\n\n![criteria](criteria.png)\n\n"
     << "## Position, estimated vs true (cf. paper figs. 17, 20)\n\n![position](position.png)\n\n"
     << "## Overlays (cf. paper figs. 15, 18)\n\nGreen box: tracked ROI; yellow: detection; "
        "cross: ROI centre; small red cross: true centre.\n\n";
  for (const auto& o : overlays)
    md << "![" << o.second << "](" << o.first << ")  \n" << o.second << "\n\n";
  md << "## Files\n\n- `frames.csv`: one row per input frame (`status`: processed, or why not)\n- `plot.dat`, `criteria.gp`, "
        "`position.gp`: the plots' data and gnuplot scripts\n- `replay.candump.log`: every CAN "
        "frame the firmware sent (read it with aarvis-canmon)\n";
  if (!notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& n : notes) md << "- " << n << "\n";
  }
  md << "\n## Summary (as printed)\n\n```\n" << format_summary(s) << "```\n";
  md.close();
  if (!md) throw InputError(path + ": write failed");
  for (const std::string& n : notes)
    (void)std::fprintf(stderr, "aarvis-replay: note: %s\n", n.c_str());
}

}  // namespace

Result run(const Options& opt) {
  Result res;
  Summary& s = res.summary;
  // The output folder holds this run only (out_dir.hpp): the previous run's
  // files go first, and a run that fails removes its own.
  OutDir out(opt.out_dir,
             {opt.input, opt.raw_file, opt.calib, opt.mask, opt.templates, opt.truth, opt.config});
  out.begin();
  Staged st;
  sim::TruthTable truth;
  try {
    check_input(opt, out.dir(), st, s);
    s.have_truth = read_truth(opt, st.asset_dir, truth);
    stage(opt, out, st);
    std::vector<FrameRow> seen = play(opt, st, out, s.frames);
    s.interrupted = app::Firmware::stop_requested();
    res.rows = all_rows(seen, s.frames, s.interrupted, s.rate_hz);
    summarise(res.rows, truth, st.cfg.tracker.thr_c_percent / 100.0, s);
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
