#include "monitor.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "aarvis/integrity/faults.hpp"
#include "candump.hpp"
#include "live.hpp"

namespace aarvis::canmon {

using icd::MessageType;

namespace {

constexpr MessageType kTypes[icd::kMessageCount] = {
    MessageType::DroguePos, MessageType::DrogueQuality, MessageType::DrogueCriteria,
    MessageType::DrogueRaw, MessageType::StatusA,       MessageType::StatusB,
    MessageType::StatusC,   MessageType::Command,       MessageType::DrogueIntegrity,
    MessageType::DrogueVel, MessageType::DrogueTime,    MessageType::NodeStatus,
    MessageType::TimeSync};

std::size_t index(MessageType t) { return static_cast<std::size_t>(t); }

bool is_fast(MessageType t) {
  return t == MessageType::DroguePos || t == MessageType::DrogueQuality ||
         t == MessageType::DrogueCriteria || t == MessageType::DrogueRaw ||
         t == MessageType::DrogueIntegrity || t == MessageType::DrogueVel ||
         t == MessageType::DrogueTime;
}

std::string fmt(const char* f, double v) {
  char b[64];
  (void)std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string time_text(std::int64_t ns) {
  char b[48];
  const std::int64_t us = ns / 1000;
  (void)std::snprintf(b, sizeof b, "%lld.%06lld", static_cast<long long>(us / 1000000),
                      static_cast<long long>(us % 1000000));
  return b;
}

std::string hex_id(std::uint32_t id) {
  char b[16];
  (void)std::snprintf(b, sizeof b, "0x%03X", static_cast<unsigned>(id));
  return b;
}

std::string version_text(const icd::StatusC& c) {
  return std::to_string(c.version_major) + "." + std::to_string(c.version_minor) + "." +
         std::to_string(c.version_patch);
}

// CSV columns after the common ones (one wide table; empty where n/a).
const char* const kCsvFields[] = {"x_m",
                                  "y_m",
                                  "z_m",
                                  "state",
                                  "valid",
                                  "source",
                                  "sigma_x_m",
                                  "sigma_y_m",
                                  "sigma_z_m",
                                  "mae_coarse",
                                  "roi_jump_xy_px",
                                  "roi_jump_w_px",
                                  "in_image_pct",
                                  "latency_ms",
                                  "fired_mae",
                                  "fired_jump",
                                  "fired_in_image",
                                  "tracking_enabled",
                                  "health",
                                  "timing_slips",
                                  "dropped_frames",
                                  "cycle_time_max_ms",
                                  "can_errors",
                                  "commands_accepted",
                                  "commands_rejected",
                                  "version",
                                  "uptime_s",
                                  "command",
                                  "command_status",
                                  "vx_mps",
                                  "vy_mps",
                                  "vz_mps",
                                  "sigma_vx_mps",
                                  "sigma_vy_mps",
                                  "sigma_vz_mps",
                                  "sample_time_us",
                                  "time_sync",
                                  "filter_resets",
                                  "mode",
                                  "icd_version",
                                  "node_health",
                                  "node_id",
                                  "fc_previous_tx_us",
                                  "rx",
                                  "pl_x_m",
                                  "pl_y_m",
                                  "pl_z_m",
                                  "reasons"};
constexpr std::size_t kCsvFieldCount = sizeof kCsvFields / sizeof kCsvFields[0];

struct Fields {
  std::vector<std::pair<std::string, std::string>> kv;  // for --lines
  std::string csv[kCsvFieldCount];
  void set(const char* name, const std::string& value) {
    kv.emplace_back(name, value);
    for (std::size_t i = 0; i < kCsvFieldCount; ++i) {
      if (std::string(kCsvFields[i]) == name) csv[i] = value;
    }
  }
};

std::string b01(bool b) { return b ? "1" : "0"; }

}  // namespace

double MessageStats::rate_hz() const {
  if (frames < 2 || last_ns <= first_ns) return 0.0;
  return static_cast<double>(frames - 1) / (static_cast<double>(last_ns - first_ns) * 1e-9);
}

double MessageStats::jitter_s() const {
  return intervals > 1 ? std::sqrt(m2 / static_cast<double>(intervals - 1)) : 0.0;
}

Monitor::Monitor(const MonitorOptions& options) : options_(options), commands_(options.ids) {
  for (MessageType t : kTypes) {
    const std::int64_t period = is_fast(t)                  ? options.fast_period_ns
                                : t == MessageType::Command ? 0
                                                            : options.status_period_ns;
    checkers_[index(t)] = icd::E2eChecker(icd::data_id(t), period, options.timeout_ns);
  }
  // Same base ID; the library's default timeouts unless --timeout-ms is given.
  if (aarvis_rx_init(&rx_, options.ids.base_id) == 0) (void)aarvis_rx_init(&rx_, icd::kDefaultBaseId);
  if (options.timeout_ns > 0) {
    for (auto& c : rx_.config) c.timeout_us = static_cast<std::uint32_t>(options.timeout_ns / 1000);
  }
}

const icd::E2eCounters& Monitor::e2e(MessageType type) const {
  return checkers_[index(type)].counters();
}

const MessageStats& Monitor::stats(MessageType type) const { return stats_[index(type)]; }

std::uint64_t Monitor::e2e_errors() const {
  std::uint64_t n = 0;
  for (const auto& c : checkers_) {
    const icd::E2eCounters& k = c.counters();
    n += k.lost + k.repeated + k.corrupt + k.wrong_data_id + k.wrong_length;
  }
  return n;
}

void Monitor::write_csv_header(std::ostream& csv) {
  csv << "time_s,can_id,message,counter,e2e,lost,decode";
  for (const char* f : kCsvFields) csv << ',' << f;
  csv << '\n';
}

void Monitor::on_frame(const hal::CanFrame& frame, std::ostream* line, std::ostream* csv) {
  const bool backwards = total_frames_ > 0 && frame.timestamp_ns < last_ns_;
  if (backwards) ++time_reversals_;
  ++total_frames_;
  last_ns_ = frame.timestamp_ns;
  rx_last_us_ = frame.timestamp_ns / 1000;
  const aarvis_rx_status_t rx_status = aarvis_rx_feed(
      &rx_, frame.id, frame.extended ? 1 : 0, frame.dlc, frame.data, rx_last_us_);
  MessageType type{};
  if (frame.extended || !options_.ids.lookup(frame.id, type)) {
    ++other_frames_;
    if (line != nullptr) {
      *line << time_text(frame.timestamp_ns) << ' ' << hex_id(frame.id)
            << " (not ICD) dlc=" << static_cast<int>(frame.dlc) << '\n';
    }
    return;
  }
  MessageStats& st = stats_[index(type)];
  if (st.frames == 0) {
    st.first_ns = frame.timestamp_ns;
  } else if (frame.timestamp_ns >= st.last_ns) {
    // (If time went back there is no interval: a negative one would be a
    // false minimum.)
    const double dt = static_cast<double>(frame.timestamp_ns - st.last_ns) * 1e-9;
    ++st.intervals;
    const double d = dt - st.mean_s;
    st.mean_s += d / static_cast<double>(st.intervals);
    st.m2 += d * (dt - st.mean_s);
    st.min_s = st.intervals == 1 ? dt : std::min(st.min_s, dt);
    st.max_s = st.intervals == 1 ? dt : std::max(st.max_s, dt);
  }
  st.last_ns = frame.timestamp_ns;
  ++st.frames;

  const icd::E2eResult result = checkers_[index(type)].check(frame);
  Fields f;
  icd::DecodeStatus ds = icd::DecodeStatus::Ok;
  // Values are decoded and shown even for rejected frames (flagged by the
  // e2e column); only accepted frames update the "latest" values.
  const bool take = result.accepted();
  switch (type) {
    case MessageType::DroguePos: {
      icd::DroguePos m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("x_m", fmt("%.3f", m.x_m));
        f.set("y_m", fmt("%.3f", m.y_m));
        f.set("z_m", fmt("%.3f", m.z_m));
        f.set("state", icd::to_string(m.state));
        f.set("valid", b01(m.valid));
        if (take) {
          pos_ = m;
          have_pos_ = true;
        }
      }
      break;
    }
    case MessageType::DrogueQuality: {
      icd::DrogueQuality m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("sigma_x_m", fmt("%.3f", m.sigma_x_m));
        f.set("sigma_y_m", fmt("%.3f", m.sigma_y_m));
        f.set("sigma_z_m", fmt("%.3f", m.sigma_z_m));
        if (take) {
          quality_ = m;
          have_quality_ = true;
        }
      }
      break;
    }
    case MessageType::DrogueCriteria: {
      icd::DrogueCriteria m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("mae_coarse", fmt("%.1f", m.mae_coarse));
        f.set("roi_jump_xy_px", fmt("%.1f", m.roi_jump_xy_px));
        f.set("roi_jump_w_px", fmt("%.1f", m.roi_jump_w_px));
        f.set("in_image_pct", fmt("%.1f", m.in_image_pct));
        // Empty: the cycle processed no camera frame (latency undefined).
        f.set("latency_ms", m.latency_valid ? fmt("%.2f", m.latency_ms) : std::string());
        f.set("fired_mae", b01(m.fired_mae));
        f.set("fired_jump", b01(m.fired_jump));
        f.set("fired_in_image", b01(m.fired_in_image));
        if (take) {
          criteria_ = m;
          have_criteria_ = true;
        }
      }
      break;
    }
    case MessageType::DrogueRaw: {
      icd::DrogueRaw m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("x_m", fmt("%.3f", m.x_m));
        f.set("y_m", fmt("%.3f", m.y_m));
        f.set("z_m", fmt("%.3f", m.z_m));
        f.set("valid", b01(m.valid));
        f.set("source", icd::to_string(m.source));
        if (take) {
          raw_ = m;
          have_raw_ = true;
        }
      }
      break;
    }
    case MessageType::DrogueVel: {
      icd::DrogueVel m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        auto sg = [](double v) { return std::isinf(v) ? std::string("none") : fmt("%.2f", v); };
        f.set("valid", b01(m.valid));
        f.set("vx_mps", fmt("%.2f", m.vx_mps));
        f.set("vy_mps", fmt("%.2f", m.vy_mps));
        f.set("vz_mps", fmt("%.2f", m.vz_mps));
        f.set("sigma_vx_mps", sg(m.sigma_vx_mps));
        f.set("sigma_vy_mps", sg(m.sigma_vy_mps));
        f.set("sigma_vz_mps", sg(m.sigma_vz_mps));
      }
      break;
    }
    case MessageType::DrogueTime: {
      icd::DrogueTime m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("sample_time_us", std::to_string(m.sample_time_us));
        f.set("time_sync", icd::to_string(m.sync));
        f.set("filter_resets", std::to_string(m.filter_resets));
        f.set("mode", icd::to_string(m.mode));
        f.set("icd_version", std::to_string(m.icd_version));
      }
      break;
    }
    case MessageType::NodeStatus: {
      icd::NodeStatus m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("node_health", icd::to_string(m.health));
        f.set("node_id", std::to_string(m.node_id));
        f.set("mode", icd::to_string(m.mode));
        f.set("uptime_s", std::to_string(m.uptime_s));
      }
      break;
    }
    case MessageType::TimeSync: {
      icd::TimeSync m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) f.set("fc_previous_tx_us", std::to_string(m.previous_tx_time_us));
      break;
    }
    case MessageType::DrogueIntegrity: {
      icd::DrogueIntegrity m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        auto pl = [](double v) { return std::isinf(v) ? std::string("none") : fmt("%.2f", v); };
        f.set("pl_x_m", pl(m.pl_x_m));
        f.set("pl_y_m", pl(m.pl_y_m));
        f.set("pl_z_m", pl(m.pl_z_m));
        char reasons[128];
        f.set("reasons", integrity::describe(m.reasons, reasons, sizeof reasons));
        if (take) {
          integrity_ = m;
          have_integrity_ = true;
        }
      }
      break;
    }
    case MessageType::StatusA: {
      icd::StatusA m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("tracking_enabled", b01(m.tracking_enabled));
        char h[8];
        (void)std::snprintf(h, sizeof h, "0x%02X", m.health);
        f.set("health", h);
        f.set("timing_slips", std::to_string(m.timing_slips));
        f.set("dropped_frames", std::to_string(m.dropped_frames));
        f.set("cycle_time_max_ms", fmt("%.1f", m.cycle_time_max_ms));
        if (take) {
          status_a_ = m;
          have_a_ = true;
        }
      }
      break;
    }
    case MessageType::StatusB: {
      icd::StatusB m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("can_errors", std::to_string(m.can_errors));
        f.set("commands_accepted", std::to_string(m.commands_accepted));
        f.set("commands_rejected", std::to_string(m.commands_rejected));
        if (take) {
          status_b_ = m;
          have_b_ = true;
        }
      }
      break;
    }
    case MessageType::StatusC: {
      icd::StatusC m;
      ds = icd::decode(frame, m);
      if (ds == icd::DecodeStatus::Ok) {
        f.set("version", version_text(m));
        f.set("uptime_s", std::to_string(m.uptime_s));
        if (take) {
          status_c_ = m;
          have_c_ = true;
        }
      }
      break;
    }
    case MessageType::Command: {
      icd::Command m{};
      ds = icd::decode(frame, m);
      icd::Command accepted{};
      const icd::CommandStatus cs = commands_.receive(frame, accepted);
      if (ds == icd::DecodeStatus::Ok) f.set("command", icd::to_string(m));
      f.set("command_status", icd::to_string(cs));
      if (cs == icd::CommandStatus::Accepted) {
        command_ = accepted;
        have_command_ = true;
      }
      break;
    }
  }
  if (ds == icd::DecodeStatus::BadValue) ++st.decode_errors;
  f.set("rx", aarvis_rx_status_name(rx_status));

  if (line != nullptr) {
    *line << time_text(frame.timestamp_ns) << ' ' << hex_id(frame.id) << ' ' << icd::to_string(type)
          << " ctr=" << static_cast<int>(icd::e2e_counter(frame))
          << " e2e=" << icd::to_string(result.status);
    if (result.lost > 0) *line << " lost=" << result.lost;
    if (ds != icd::DecodeStatus::Ok) *line << " decode=" << icd::to_string(ds);
    for (const auto& kv : f.kv) *line << ' ' << kv.first << '=' << kv.second;
    *line << '\n';
  }
  if (csv != nullptr) {
    *csv << time_text(frame.timestamp_ns) << ',' << hex_id(frame.id) << ',' << icd::to_string(type)
         << ',' << static_cast<int>(icd::e2e_counter(frame)) << ',' << icd::to_string(result.status)
         << ',' << result.lost << ',' << icd::to_string(ds);
    for (const std::string& v : f.csv) *csv << ',' << v;
    *csv << '\n';
  }
}

// What an FC built on the receiver library saw: its counts per message and
// its consumer struct at the time of the last frame.
void Monitor::write_rx_summary(std::ostream& out) const {
  out << "receiver library (aarvis_rx, E2E Profile 2):\n";
  out << std::left << std::setw(17) << "  message" << std::right;
  const char* heads[] = {"accepted", "initial", "lost",   "repeated", "wrong_seq", "sync",
                         "crc",      "data_id", "length", "value"};
  for (const char* h : heads) out << ' ' << std::setw(9) << h;
  out << "\n";
  for (MessageType t : kTypes) {
    const aarvis_rx_counts_t& n = rx_.counts[index(t)];
    out << "  " << std::left << std::setw(15) << icd::to_string(t) << std::right;
    for (std::uint32_t v : {n.accepted, n.initial, n.lost, n.repeated, n.wrong_sequence, n.sync,
                            n.wrong_crc, n.wrong_data_id, n.wrong_length, n.bad_value}) {
      out << ' ' << std::setw(9) << v;
    }
    out << "\n";
  }
  aarvis_rx_t copy = rx_;  // aarvis_rx_get consumes "new data": not on the live state
  aarvis_rx_output_t o;
  aarvis_rx_get(&copy, rx_last_us_, &o);
  out << "  FC view at the last frame: valid " << static_cast<int>(o.valid) << ", x " << o.x_mm
      << " y " << o.y_mm << " z " << o.z_mm << " mm, state " << static_cast<int>(o.state)
      << ", e2e " << aarvis_rx_status_name(o.e2e) << ", age "
      << (o.age_us < 0 ? std::string("never") : fmt("%.1f", static_cast<double>(o.age_us) * 1e-3) + " ms")
      << ", sigma " << (o.sigma_valid != 0 ? "paired" : "none") << ", PL "
      << (o.pl_valid != 0 ? "paired" : "none") << "\n";
  out << "  FC view, ICD " << static_cast<int>(o.icd_version) << ": velocity "
      << (o.vel_valid != 0 ? std::to_string(o.v_cms[0]) + " " + std::to_string(o.v_cms[1]) + " " +
                                 std::to_string(o.v_cms[2]) + " cm/s"
                           : std::string("none"))
      << ", time sync " << static_cast<int>(o.sync) << ", filter resets "
      << static_cast<int>(o.filter_resets) << ", node " << static_cast<int>(o.node_id)
      << " health " << static_cast<int>(o.node_health) << (o.node_ok != 0 ? "" : " (stale)") << "\n";
}

void Monitor::write_summary(std::ostream& out) const {
  out << "aarvis-canmon summary: " << total_frames_ << " frames (" << other_frames_
      << " not ICD), base ID " << hex_id(options_.ids.base_id) << "\n";
  const auto col = [&out](int width, const std::string& text) {
    out << ' ' << std::setw(width) << text;
  };
  out << std::left << std::setw(15) << "message" << std::right;
  const char* heads[] = {"frames",   "rate_Hz", "jitter_ms", "min_ms", "max_ms", "lost",
                         "repeated", "corrupt", "data_id",   "length", "decode"};
  const int widths[] = {7, 9, 9, 9, 9, 6, 8, 7, 7, 6, 6};
  for (std::size_t i = 0; i < 11; ++i) col(widths[i], heads[i]);
  out << "\n";
  for (MessageType t : kTypes) {
    const MessageStats& s = stats_[index(t)];
    const icd::E2eCounters& e = checkers_[index(t)].counters();
    out << std::left << std::setw(15) << icd::to_string(t) << std::right;
    const std::string cells[] = {std::to_string(s.frames),        fmt("%.2f", s.rate_hz()),
                                 fmt("%.3f", s.jitter_s() * 1e3), fmt("%.3f", s.min_s * 1e3),
                                 fmt("%.3f", s.max_s * 1e3),      std::to_string(e.lost),
                                 std::to_string(e.repeated),      std::to_string(e.corrupt),
                                 std::to_string(e.wrong_data_id), std::to_string(e.wrong_length),
                                 std::to_string(s.decode_errors)};
    for (std::size_t i = 0; i < 11; ++i) col(widths[i], cells[i]);
    out << "\n";
  }
  out << "e2e errors total: " << e2e_errors() << "\n";
  write_rx_summary(out);
  if (time_reversals_ > 0) {
    out << "time went backwards: " << time_reversals_
        << " frames stamped before the frame preceding them (their intervals left out)\n";
  }
  if (have_pos_) {
    out << "last position: x " << fmt("%.3f", pos_.x_m) << " y " << fmt("%.3f", pos_.y_m) << " z "
        << fmt("%.3f", pos_.z_m) << " m, state " << icd::to_string(pos_.state) << ", valid "
        << b01(pos_.valid) << "\n";
  }
  if (have_quality_) {
    out << "last sigma: x " << fmt("%.3f", quality_.sigma_x_m) << " y "
        << fmt("%.3f", quality_.sigma_y_m) << " z " << fmt("%.3f", quality_.sigma_z_m) << " m\n";
  }
  if (have_raw_) {
    out << "last raw: x " << fmt("%.3f", raw_.x_m) << " y " << fmt("%.3f", raw_.y_m) << " z "
        << fmt("%.3f", raw_.z_m) << " m, source " << icd::to_string(raw_.source) << ", valid "
        << b01(raw_.valid) << "\n";
  }
  if (have_integrity_) {
    char reasons[128];
    auto pl = [](double v) { return std::isinf(v) ? std::string("none") : fmt("%.2f", v); };
    out << "last integrity: PL x " << pl(integrity_.pl_x_m) << " y " << pl(integrity_.pl_y_m)
        << " z " << pl(integrity_.pl_z_m) << " m, reasons "
        << integrity::describe(integrity_.reasons, reasons, sizeof reasons) << "\n";
  }
  if (have_criteria_) {
    out << "last criteria: MAE " << fmt("%.1f", criteria_.mae_coarse) << ", jump "
        << fmt("%.1f", criteria_.roi_jump_xy_px) << "/" << fmt("%.1f", criteria_.roi_jump_w_px)
        << " px, in-image " << fmt("%.1f", criteria_.in_image_pct) << " %, fired "
        << (criteria_.fired_mae ? "A" : "-") << (criteria_.fired_jump ? "B" : "-")
        << (criteria_.fired_in_image ? "C" : "-") << ", latency "
        << (criteria_.latency_valid ? fmt("%.2f", criteria_.latency_ms) + " ms" : "none (no frame)")
        << "\n";
  }
  if (have_a_) {
    char h[8];
    (void)std::snprintf(h, sizeof h, "0x%02X", status_a_.health);
    out << "status: mode " << (status_a_.tracking_enabled ? "track" : "standby") << ", health " << h
        << ", timing slips " << status_a_.timing_slips << ", dropped frames " << status_a_.dropped_frames
        << ", cycle max " << fmt("%.1f", status_a_.cycle_time_max_ms) << " ms\n";
  }
  if (have_b_) {
    out << "status: CAN errors " << status_b_.can_errors << ", commands accepted "
        << status_b_.commands_accepted << ", rejected " << status_b_.commands_rejected << "\n";
  }
  if (have_c_) {
    out << "status: version " << version_text(status_c_) << ", uptime " << status_c_.uptime_s
        << " s\n";
  }
  const icd::CommandCounters& c = commands_.counters();
  if (stats_[index(MessageType::Command)].frames > 0) {
    out << "commands seen: accepted " << c.accepted << ", rejected " << c.rejected() << " (crc "
        << c.bad_crc << ", data id " << c.wrong_data_id << ", counter " << c.bad_counter
        << ", value " << c.bad_value << ", length " << c.wrong_length << ")";
    if (have_command_) out << ", last " << icd::to_string(command_);
    out << "\n";
  }
}

// ---- command line ------------------------------------------------------------------

namespace {

const char* const kUsage =
    "usage: aarvis-canmon [options] [LOG|-]\n"
    "  Decodes aarvis ICD frames from a candump log (candump -l format or candump's\n"
    "  default format, from a file or '-' = stdin), checks E2E, prints a summary.\n"
    "  --lines             one line per frame on stdout\n"
    "  --csv FILE          one CSV row per ICD frame\n"
    "  --base-id ID        ICD base CAN ID, decimal or 0x hex (default 0x300)\n"
    "  --status-rate HZ    nominal status rate, for loss counting beyond 15 frames\n"
    "  --timeout-ms MS     a message is stale after MS without a valid frame\n"
    "  --fail-on-e2e       exit 3 if any frame was lost, repeated or corrupt, or time\n"
    "                      went backwards\n"
    "  --live IFACE        read from a SocketCAN interface (e.g. can0, vcan0)\n"
    "  --view              refreshing terminal view (live or stdin)\n"
    "  --command CMD       write a COMMAND frame (standby|track|reset|record-start|\n"
    "                      record-stop) as a candump -l line on stdout and exit (no\n"
    "                      LOG); with --live: send it on IFACE and confirm\n"
    "                      it from the firmware's STATUS_B within 6 s (exit 4: rejected or\n"
    "                      not confirmed)\n"
    "  --counter N         alive counter of --command (0..15; default: 0 for a log line,\n"
    "                      live: the last one sent on IFACE + 1)\n"
    "  --iface NAME        interface name written by --command (default vcan0)\n"
    "exit: 0 ok, 1 usage or I/O error, 2 malformed input (file:line named), 3 E2E errors,\n"
    "      4 live command rejected or not confirmed\n";

bool parse_number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !s.empty() && end != nullptr && *end == '\0' && std::isfinite(v);
}

// A CAN ID as decimal or 0x hex. A leading 0 (C's octal: 0600 = 0x180) is
// refused rather than guessed: it was read as octal, so every frame was "not ICD".
bool parse_can_id(const std::string& s, unsigned long& id, std::string& why) {
  const bool hex = s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
  const std::string digits = hex ? s.substr(2) : s;
  if (digits.empty() || digits.size() > 8) {
    why = "not a decimal or 0x-hex number";
    return false;
  }
  for (char c : digits) {
    if (hex ? std::isxdigit(static_cast<unsigned char>(c)) == 0 : (c < '0' || c > '9')) {
      why = "not a decimal or 0x-hex number";
      return false;
    }
  }
  if (!hex && digits.size() > 1 && digits[0] == '0') {
    why = "a leading 0 is ambiguous (octal?): write it in decimal (" +
          std::to_string(std::strtoul(digits.c_str(), nullptr, 10)) + ") or hex (0x" +
          digits.substr(digits.find_first_not_of('0') == std::string::npos
                            ? digits.size() - 1
                            : digits.find_first_not_of('0')) +
          ")";
    return false;
  }
  id = std::strtoul(digits.c_str(), nullptr, hex ? 16 : 10);
  return true;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int canmon_main(int argc, const char* const* argv, std::istream& in, std::ostream& out,
                std::ostream& err) {
  MonitorOptions opt;
  bool lines = false, view = false, fail_on_e2e = false;
  std::string csv_path, input, live_iface, command_name, cmd_iface = "vcan0";
  int counter = -1;  // --command: live picks the next one, a log line uses 0
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& v) {
      if (i + 1 >= argc) {
        err << "aarvis-canmon: " << a << " needs a value\n" << kUsage;
        return false;
      }
      v = argv[++i];
      return true;
    };
    std::string v;
    double d = 0.0;
    if (a == "-h" || a == "--help") {
      out << kUsage;
      return 0;
    }
    if (a == "--lines") {
      lines = true;
    } else if (a == "--view") {
      view = true;
    } else if (a == "--fail-on-e2e") {
      fail_on_e2e = true;
    } else if (a == "--csv") {
      if (!value(csv_path)) return 1;
    } else if (a == "--live") {
      if (!value(live_iface)) return 1;
    } else if (a == "--command") {
      if (!value(command_name)) return 1;
    } else if (a == "--iface") {
      if (!value(cmd_iface)) return 1;
    } else if (a == "--counter") {
      if (!value(v)) return 1;
      if (!parse_number(v, d) || d < 0 || d > 15 || d != std::floor(d)) {
        err << "aarvis-canmon: --counter must be 0..15, got '" << v << "'\n";
        return 1;
      }
      counter = static_cast<int>(d);
    } else if (a == "--base-id") {
      if (!value(v)) return 1;
      unsigned long id = 0;
      std::string why;
      if (!parse_can_id(v, id, why)) {
        err << "aarvis-canmon: --base-id '" << v << "': " << why << "\n";
        return 1;
      }
      opt.ids.base_id = static_cast<std::uint32_t>(id);
      if (id > 0x7FF || !opt.ids.valid()) {
        err << "aarvis-canmon: --base-id must be 0..0x7F7 (9 IDs), got '" << v << "'\n";
        return 1;
      }
    } else if (a == "--status-rate" || a == "--timeout-ms") {
      if (!value(v)) return 1;
      if (!parse_number(v, d) || d <= 0) {
        err << "aarvis-canmon: " << a << " must be a positive number, got '" << v << "'\n";
        return 1;
      }
      if (a == "--status-rate") {
        opt.status_period_ns = static_cast<std::int64_t>(std::llround(1e9 / d));
      } else {
        opt.timeout_ns = static_cast<std::int64_t>(std::llround(d * 1e6));
      }
    } else if (a.size() > 1 && a[0] == '-' && a != "-") {
      err << "aarvis-canmon: unknown option '" << a << "'\n" << kUsage;
      return 1;
    } else if (input.empty()) {
      input = a;
    } else {
      err << "aarvis-canmon: more than one input ('" << input << "', '" << a << "')\n";
      return 1;
    }
  }

  if (!command_name.empty() && !input.empty()) {
    // --command writes (or sends) one frame; it reads nothing, so a LOG
    // given with it would be silently ignored.
    err << "aarvis-canmon: --command writes a COMMAND frame and reads no log: drop '" << input
        << "' or --command\n";
    return 1;
  }
  if (!command_name.empty()) {
    icd::Command c{};
    if (command_name == "standby") {
      c = icd::Command::Standby;
    } else if (command_name == "track") {
      c = icd::Command::Track;
    } else if (command_name == "reset") {
      c = icd::Command::Reset;
    } else if (command_name == "record-start") {
      c = icd::Command::RecordStart;
    } else if (command_name == "record-stop") {
      c = icd::Command::RecordStop;
    } else {
      err << "aarvis-canmon: unknown command '" << command_name
          << "' (standby|track|reset|record-start|record-stop)\n";
      return 1;
    }
    if (!live_iface.empty()) {
      // Live: send, then read the firmware's verdict from STATUS_B.
      std::string e;
      const int rc = live_command(live_iface, c, counter, opt.ids, 6000, out, e);
      if (rc == 1) err << "aarvis-canmon: " << e << "\n";
      return rc;
    }
    hal::CanFrame f;
    f.timestamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
    icd::encode(c, static_cast<std::uint8_t>(counter < 0 ? 0 : counter), opt.ids, f);
    out << format_log_line(f, cmd_iface) << "\n";
    return 0;
  }

  std::unique_ptr<std::ofstream> csv;
  if (!csv_path.empty()) {
    csv = std::make_unique<std::ofstream>(csv_path);
    if (!*csv) {
      err << "aarvis-canmon: cannot write " << csv_path << "\n";
      return 1;
    }
    Monitor::write_csv_header(*csv);
  }
  Monitor mon(opt);
  std::ostream* line_out = lines ? &out : nullptr;

  if (!live_iface.empty()) {
    std::string e;
    const int rc = run_live(live_iface, mon, line_out, csv.get(), view, out, e);
    if (rc != 0) {
      err << "aarvis-canmon: " << e << "\n";
      return 1;
    }
  } else {
    std::ifstream file;
    std::istream* src = &in;
    std::string name = "<stdin>";
    if (!input.empty() && input != "-") {
      file.open(input);
      if (!file) {
        err << "aarvis-canmon: cannot open " << input << "\n";
        return 1;
      }
      src = &file;
      name = input;
    }
    std::string text;
    std::size_t lineno = 0;
    std::int64_t last_view = 0;
    std::uint64_t reversals = 0;
    while (std::getline(*src, text)) {
      ++lineno;
      if (!text.empty() && text.back() == '\r') text.pop_back();
      if (lineno == 1) {
        bool bom = false;
        text = strip_utf8_bom(text, bom);  // an editor's byte-order mark, not a field
      }
      CandumpLine parsed;
      std::string e;
      const ParseResult r = parse_candump_line(text, parsed, e);
      if (r == ParseResult::Blank) continue;
      if (r == ParseResult::Error) {
        err << name << ":" << lineno << ": " << e << "\n";
        return 2;
      }
      if (!parsed.has_time) parsed.frame.timestamp_ns = now_ns();
      mon.on_frame(parsed.frame, line_out, csv.get());
      if (mon.time_reversals() != reversals) {
        if (reversals == 0) {
          err << name << ":" << lineno
              << ": warning: time goes backwards (a frame stamped before the one before it)"
              << (fail_on_e2e ? "" : "; counted in the summary, an error with --fail-on-e2e")
              << "\n";
        }
        reversals = mon.time_reversals();
      }
      if (view && now_ns() - last_view > 250000000) {
        last_view = now_ns();
        out << "\033[H\033[2J";
        mon.write_summary(out);
        out.flush();
      }
    }
    if (src->bad()) {
      err << "aarvis-canmon: read error on " << name << "\n";
      return 1;
    }
  }
  if (view) out << "\033[H\033[2J";
  mon.write_summary(out);
  if (csv) {
    csv->close();
    if (!*csv) {
      err << "aarvis-canmon: error writing " << csv_path << "\n";
      return 1;
    }
  }
  return fail_on_e2e && mon.e2e_errors() + mon.time_reversals() > 0 ? 3 : 0;
}

}  // namespace aarvis::canmon
