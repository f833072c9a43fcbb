// Writes test vectors for the third-party DBC check (check_dbc.js): frames
// encoded by aarvis::icd, each with the physical values aarvis::icd decodes
// from it, keyed by the DBC signal names. One JSON object per line:
//   {"message":"DROGUE_POS","id":768,"data":[...],"values":{"X":1.234,...},
//    "names":{"State":"tracking"}}
// Usage: icd_dbc_vectors OUTPUT_FILE
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "aarvis/icd/messages.hpp"
#include "vector_json.hpp"

using namespace aarvis::icd;
using aarvis::hal::CanFrame;
using aarvis::icd::dbc_check::json;
using aarvis::icd::dbc_check::Vector;

namespace {

Vector header(const CanFrame& f) {
  Vector v;
  v.frame = f;
  v.values.emplace_back("CRC", f.data[0]);
  v.values.emplace_back("Counter", e2e_counter(f));
  return v;
}

// Deterministic pseudo-random doubles in [lo, hi] (LCG; reproducible vectors).
struct Lcg {
  std::uint64_t s = 0x2545F4914F6CDD1DULL;
  double uniform(double lo, double hi) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(s >> 11U) / 9007199254740992.0;
  }
};

bool failed = false;
void require_ok(DecodeStatus s, const char* what) {
  if (s != DecodeStatus::Ok) {
    std::cerr << "icd_dbc_vectors: decode of " << what << " failed: " << to_string(s) << "\n";
    failed = true;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: icd_dbc_vectors OUTPUT_FILE\n";
    return 2;
  }
  const IdMap ids{};
  std::vector<Vector> out;
  Lcg rng;
  const double edges[] = {0.0, 0.0005, -0.0005, 1.2345, -1.2345, 32.767, -32.768, 40.0, -40.0};
  for (int i = 0; i < 40; ++i) {
    const auto counter = static_cast<std::uint8_t>(i & 15);
    const bool edge = i < 9;
    const double e = edge ? edges[i] : 0.0;

    DroguePos p;
    p.x_m = edge ? e : rng.uniform(-35.0, 35.0);
    p.y_m = edge ? -e : rng.uniform(-3.0, 3.0);
    p.z_m = edge ? e / 3.0 : rng.uniform(-3.0, 3.0);
    p.state = static_cast<TrackState>(i % kTrackStateCount);
    p.valid = p.state == TrackState::Tracking || p.state == TrackState::Coasting;
    CanFrame f;
    encode(p, counter, ids, f);
    DroguePos dp;
    require_ok(decode(f, dp), "DROGUE_POS");
    Vector v = header(f);
    v.values.emplace_back("State", static_cast<double>(dp.state));
    v.values.emplace_back("Valid", dp.valid ? 1 : 0);
    v.values.emplace_back("X", dp.x_m);
    v.values.emplace_back("Y", dp.y_m);
    v.values.emplace_back("Z", dp.z_m);
    v.names.emplace_back("State", to_string(dp.state));
    out.push_back(v);

    DrogueQuality q;
    q.sigma_x_m = edge ? e : rng.uniform(0.0, 0.5);
    q.sigma_y_m = edge ? -e : rng.uniform(0.0, 0.1);
    q.sigma_z_m = edge ? e * 3.0 : rng.uniform(0.0, 70.0);
    encode(q, counter, ids, f);
    DrogueQuality dq;
    require_ok(decode(f, dq), "DROGUE_QUALITY");
    v = header(f);
    v.values.emplace_back("SigmaX", dq.sigma_x_m);
    v.values.emplace_back("SigmaY", dq.sigma_y_m);
    v.values.emplace_back("SigmaZ", dq.sigma_z_m);
    out.push_back(v);

    DrogueCriteria c;
    c.mae_coarse = rng.uniform(0.0, 140.0);
    c.roi_jump_xy_px = rng.uniform(0.0, 30.0);
    c.roi_jump_w_px = rng.uniform(0.0, 30.0);
    c.in_image_pct = rng.uniform(-5.0, 105.0);
    c.latency_ms = edge ? e * 1000.0 : rng.uniform(0.0, 700.0);
    c.fired_mae = (i & 1) != 0;
    c.fired_jump = (i & 2) != 0;
    c.fired_in_image = (i & 4) != 0;
    c.latency_valid = i % 5 != 3;  // some cycles without a frame
    encode(c, counter, ids, f);
    DrogueCriteria dc;
    require_ok(decode(f, dc), "DROGUE_CRITERIA");
    v = header(f);
    v.values.emplace_back("FiredMae", dc.fired_mae ? 1 : 0);
    v.values.emplace_back("FiredJump", dc.fired_jump ? 1 : 0);
    v.values.emplace_back("FiredInImage", dc.fired_in_image ? 1 : 0);
    v.values.emplace_back("MaeCoarse", dc.mae_coarse);
    v.values.emplace_back("RoiJumpXY", dc.roi_jump_xy_px);
    v.values.emplace_back("RoiJumpW", dc.roi_jump_w_px);
    v.values.emplace_back("InImage", dc.in_image_pct);
    // A DBC tool decodes "no frame" (raw 0xFFFF) as 655.35. (The DBC's
    // VAL_ names raw 65535 "no_frame"; candied looks value tables up by the
    // physical value, so it does not name it: docs/icd.md, "DBC tools".)
    v.values.emplace_back("Latency", dc.latency_valid ? dc.latency_ms : 655.35);
    out.push_back(v);

    DrogueRaw r;
    r.x_m = edge ? -e : rng.uniform(-35.0, 35.0);
    r.y_m = edge ? e : rng.uniform(-3.0, 3.0);
    r.z_m = edge ? e : rng.uniform(-3.0, 3.0);
    r.source = static_cast<RawSource>(i % kRawSourceCount);
    r.valid = r.source != RawSource::None;
    encode(r, counter, ids, f);
    DrogueRaw dr;
    require_ok(decode(f, dr), "DROGUE_RAW");
    v = header(f);
    v.values.emplace_back("Source", static_cast<double>(dr.source));
    v.values.emplace_back("Valid", dr.valid ? 1 : 0);
    v.values.emplace_back("X", dr.x_m);
    v.values.emplace_back("Y", dr.y_m);
    v.values.emplace_back("Z", dr.z_m);
    v.names.emplace_back("Source", to_string(dr.source));
    out.push_back(v);

    DrogueIntegrity in;
    in.pl_x_m = edge ? 41.0 : rng.uniform(0.0, 40.0);  // 41 m: raw 4095, the DBC's 40.95
    in.pl_y_m = rng.uniform(0.0, 2.0);
    in.pl_z_m = rng.uniform(0.0, 2.0);
    in.reasons = static_cast<std::uint16_t>((i * 97) & kReasonsDefinedMask);
    encode(in, counter, ids, f);
    DrogueIntegrity di;
    require_ok(decode(f, di), "DROGUE_INTEGRITY");
    v = header(f);
    // The DBC scales the raw value; 4095 (decoded +inf here) is 40.95 there.
    auto dbc_pl = [](double m) { return std::isinf(m) ? 40.95 : m; };
    v.values.emplace_back("PlX", dbc_pl(di.pl_x_m));
    v.values.emplace_back("PlY", dbc_pl(di.pl_y_m));
    v.values.emplace_back("PlZ", dbc_pl(di.pl_z_m));
    v.values.emplace_back("Reasons", static_cast<double>(di.reasons));
    out.push_back(v);

    StatusA a;
    a.tracking_enabled = (i & 1) != 0;
    a.health = static_cast<std::uint8_t>((i * 37) & health::kDefinedMask);
    a.timing_slips = static_cast<std::uint32_t>(i * 1777);
    a.dropped_frames = static_cast<std::uint32_t>(i * 3001);
    a.cycle_time_max_ms = rng.uniform(0.0, 30.0);
    encode(a, counter, ids, f);
    StatusA da;
    require_ok(decode(f, da), "STATUS_A");
    v = header(f);
    v.values.emplace_back("TrackingEnabled", da.tracking_enabled ? 1 : 0);
    const char* health_names[] = {"CameraFault",   "FrameStale",    "CycleOverrun", "CanDegraded",
                                  "CommandReject", "PipelineFault", "TimingSlip"};
    for (unsigned b = 0; b < 7; ++b) {
      v.values.emplace_back(health_names[b], (da.health >> b) & 1U);
    }
    v.values.emplace_back("TimingSlips", da.timing_slips);
    v.values.emplace_back("DroppedFrames", da.dropped_frames);
    v.values.emplace_back("CycleTimeMax", da.cycle_time_max_ms);
    out.push_back(v);

    StatusB b;
    b.can_errors = static_cast<std::uint32_t>(i * 2003);
    b.commands_accepted = static_cast<std::uint32_t>(i * 11);
    b.commands_rejected = static_cast<std::uint32_t>(65535 - i);
    encode(b, counter, ids, f);
    StatusB db;
    require_ok(decode(f, db), "STATUS_B");
    v = header(f);
    v.values.emplace_back("CanErrors", db.can_errors);
    v.values.emplace_back("CommandsAccepted", db.commands_accepted);
    v.values.emplace_back("CommandsRejected", db.commands_rejected);
    out.push_back(v);

    StatusC s;
    s.version_major = static_cast<std::uint8_t>(i);
    s.version_minor = static_cast<std::uint8_t>(255 - i);
    s.version_patch = static_cast<std::uint8_t>(i * 7);
    s.uptime_s = static_cast<std::uint32_t>(i) * 419430U + 1U;
    encode(s, counter, ids, f);
    StatusC ds;
    require_ok(decode(f, ds), "STATUS_C");
    v = header(f);
    v.values.emplace_back("VersionMajor", ds.version_major);
    v.values.emplace_back("VersionMinor", ds.version_minor);
    v.values.emplace_back("VersionPatch", ds.version_patch);
    v.values.emplace_back("Uptime", ds.uptime_s);
    out.push_back(v);

    const auto cmd = static_cast<Command>(1 + i % 5);  // every code, 1..5
    encode(cmd, counter, ids, f);
    Command dcmd{};
    require_ok(decode(f, dcmd), "COMMAND");
    v = header(f);
    v.values.emplace_back("Command", static_cast<double>(dcmd));
    v.names.emplace_back("Command", to_string(dcmd));
    out.push_back(v);

    // ICD v2
    DrogueVel dv;
    dv.valid = (i & 1) != 0;
    dv.vx_mps = edge ? e * 11.0 : rng.uniform(-12.0, 12.0);
    dv.vy_mps = rng.uniform(-3.0, 3.0);
    dv.vz_mps = edge ? -e * 11.0 : rng.uniform(-3.0, 3.0);
    dv.sigma_vx_mps = rng.uniform(0.0, 1.5);
    dv.sigma_vy_mps = edge ? HUGE_VAL : rng.uniform(0.0, 0.2);
    dv.sigma_vz_mps = rng.uniform(0.0, 0.2);
    encode(dv, counter, ids, f);
    DrogueVel ddv;
    require_ok(decode(f, ddv), "DROGUE_VEL");
    v = header(f);
    auto dbc_sv = [](double m) { return std::isinf(m) ? 1.26 : m; };
    v.values.emplace_back("VelValid", ddv.valid ? 1 : 0);
    v.values.emplace_back("VX", ddv.vx_mps);
    v.values.emplace_back("VY", ddv.vy_mps);
    v.values.emplace_back("VZ", ddv.vz_mps);
    v.values.emplace_back("SigmaVX", dbc_sv(ddv.sigma_vx_mps));
    v.values.emplace_back("SigmaVY", dbc_sv(ddv.sigma_vy_mps));
    v.values.emplace_back("SigmaVZ", dbc_sv(ddv.sigma_vz_mps));
    out.push_back(v);

    DrogueTime tm;
    tm.sample_time_us = static_cast<std::uint32_t>(i) * 13421773U + 7U;
    tm.sync = static_cast<TimeSyncState>(i % 3);
    tm.filter_resets = static_cast<std::uint8_t>(i * 5);
    tm.mode = static_cast<EstimateMode>((i / 3) % 3);
    encode(tm, counter, ids, f);
    DrogueTime dtm;
    require_ok(decode(f, dtm), "DROGUE_TIME");
    v = header(f);
    v.values.emplace_back("TimeSync", static_cast<double>(dtm.sync));
    v.values.emplace_back("SampleTime", dtm.sample_time_us);
    v.values.emplace_back("FilterResets", dtm.filter_resets);
    v.values.emplace_back("Mode", static_cast<double>(dtm.mode));
    v.values.emplace_back("IcdVersion", dtm.icd_version);
    v.names.emplace_back("TimeSync", to_string(dtm.sync));
    v.names.emplace_back("Mode", to_string(dtm.mode));
    out.push_back(v);

    NodeStatus ns;
    ns.health = static_cast<NodeHealth>(i % 4);
    ns.mode = static_cast<NodeMode>(i % 3);
    ns.node_id = static_cast<std::uint8_t>(i % 128);
    ns.uptime_s = static_cast<std::uint32_t>(i) * 13421771U;
    encode(ns, counter, ids, f);
    NodeStatus dns;
    require_ok(decode(f, dns), "NODE_STATUS");
    v = header(f);
    v.values.emplace_back("Health", static_cast<double>(dns.health));
    v.values.emplace_back("NodeId", dns.node_id);
    v.values.emplace_back("Mode", static_cast<double>(dns.mode));
    v.values.emplace_back("Uptime", dns.uptime_s);
    v.names.emplace_back("Health", to_string(dns.health));
    v.names.emplace_back("Mode", to_string(dns.mode));
    out.push_back(v);

    TimeSync ts;
    ts.previous_tx_time_us = static_cast<std::uint64_t>(i) * 879609302221ULL;  // up to 2^48
    encode(ts, counter, ids, f);
    TimeSync dts;
    require_ok(decode(f, dts), "TIME_SYNC");
    v = header(f);
    v.values.emplace_back("PreviousTxTime", static_cast<double>(dts.previous_tx_time_us));
    out.push_back(v);
  }
  std::ofstream file(argv[1]);
  for (const Vector& v : out) {
    file << json(v) << "\n";
  }
  file.close();
  if (!file || failed) {
    std::cerr << "icd_dbc_vectors: cannot write " << argv[1] << "\n";
    return 1;
  }
  std::cout << "icd_dbc_vectors: " << out.size() << " frames -> " << argv[1] << "\n";
  return 0;
}
