// aarvis-replay: plays a recorded sequence through the flight firmware
// (lock-step, the firmware's own configuration) and writes frames.csv,
// overlays, plots and report.md. See docs/ground-test.md.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "aarvis/app/firmware.hpp"
#include "recording.hpp"
#include "replay.hpp"

namespace {

void usage() {
  std::printf(
      "usage: aarvis-replay DIR [options]\n"
      "       aarvis-replay --recording DIR [--run N] [--config FILE] [--scenario DIR]\n"
      "                     [--can-log FILE] [--quiet]\n"
      "       aarvis-replay --raw FILE --width W --height H --rate HZ [options]\n"
      "  DIR           a scenario directory (frames/000000.pgm ..., calib.yaml, probe_mask.pgm,\n"
      "                templates/, truth.csv) or a directory of 8-bit PGM frames (sorted by name)\n"
      "  --raw FILE    raw Y8/GREY stream as written by v4l2-ctl --stream-mmap --stream-to=FILE\n"
      "  --calib FILE  --mask FILE  --templates DIR  --truth FILE\n"
      "                assets (default: calib.yaml, probe_mask.pgm, templates/, truth.csv of DIR)\n"
      "  --config FILE firmware configuration (default bsp/host-sim/config.toml); its\n"
      "                \"{scenario}/...\" paths name the staged assets\n"
      "  --out DIR     output folder (default replay-out)\n"
      "  --overlay-every N   overlay every Nth frame (default 60; 0: state changes only)\n"
      "  --max-overlays N    at most N overlay pictures (default 400)\n"
      "  --no-pictures       frames.csv and the summary only\n"
      "  --assume-grey       --raw: skip the check that the stream does not look like YUYV\n"
      "  --count-compute     lock-step clock counts compute time (default: pure virtual time)\n"
      "  --quiet             no progress line\n"
      "  --recording DIR     a flight recording (firmware/recorder): play it through this\n"
      "                      firmware and compare its CAN frames with the recorded ones bit for\n"
      "                      bit; exit 0 all reproduced, 3 a difference, 1 a bad or truncated\n"
      "                      recording (named: file, record, byte)\n"
      "  --run N             the run to play (default: the newest in DIR)\n"
      "  --scenario DIR      --recording: the {scenario} folder of its configuration\n"
      "                      (default: the one the recording names)\n"
      "  --can-log FILE      --recording: write the replayed frames that the recorded bus took\n"
      "                      (candump -l format, compare with the box's candump log)\n");
}

constexpr long long kMaxInt = 1000000;  // the limit of every integer option

// A decimal integer in [lo, kMaxInt], range-checked before it is narrowed.
bool to_int(const char* s, long long lo, int& out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > kMaxInt) return false;
  out = static_cast<int>(v);
  return true;
}

// SIGINT/SIGTERM: the firmware's stop flag; the run ends at the next cycle
// (or the next frame checked or staged) and is reported as interrupted.
extern "C" void replay_on_signal(int /*sig*/) { aarvis::app::Firmware::request_stop(); }

}  // namespace

namespace {
int run_recording(const aarvis::replay::RecordingOptions& ro) {
  try {
    const aarvis::replay::RecordingResult r = aarvis::replay::replay_recording(ro);
    std::printf("\n== aarvis-replay --recording %s ==\n%s", ro.dir.c_str(),
                aarvis::replay::format_recording_summary(r).c_str());
    if (!r.error.empty()) {
      (void)std::fprintf(stderr,
                         "aarvis-replay: error: %s (the %u cycles before it were played)\n",
                         r.error.c_str(), r.cycles);
      return 1;
    }
    if (!r.stopped.empty()) {
      (void)std::fprintf(stderr, "aarvis-replay: error: %s\n", r.stopped.c_str());
      return 1;
    }
    return r.differs ? 3 : 0;
  } catch (const std::exception& e) {
    (void)std::fprintf(stderr, "aarvis-replay: error: %s\n", e.what());
    return 1;
  }
}
}  // namespace

int main(int argc, char** argv) {
  aarvis::replay::Options o;
  aarvis::replay::RecordingOptions ro;
  int run_number = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        (void)std::fprintf(stderr, "aarvis-replay: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    auto int_value = [&](int& dst, long long lo) {
      const char* v = value();
      if (!to_int(v, lo, dst)) {
        (void)std::fprintf(stderr, "aarvis-replay: %s: '%s' is not an integer in %lld..%lld\n",
                           a.c_str(), v, lo, kMaxInt);
        std::exit(2);
      }
    };
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    }
    if (a == "--recording") {
      ro.dir = value();
    } else if (a == "--run") {
      int_value(run_number, 1);
      ro.run = static_cast<std::uint32_t>(run_number);
    } else if (a == "--scenario") {
      ro.scenario = value();
    } else if (a == "--can-log") {
      ro.can_log = value();
    } else if (a == "--raw") {
      o.raw_file = value();
    } else if (a == "--width") {
      int_value(o.raw_width, 1);
    } else if (a == "--height") {
      int_value(o.raw_height, 1);
    } else if (a == "--rate") {
      const char* v = value();
      char* end = nullptr;
      o.raw_rate_hz = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(o.raw_rate_hz > 0)) {
        (void)std::fprintf(stderr, "aarvis-replay: --rate: '%s' is not a positive rate\n", v);
        return 2;
      }
    } else if (a == "--calib") {
      o.calib = value();
    } else if (a == "--mask") {
      o.mask = value();
    } else if (a == "--templates") {
      o.templates = value();
    } else if (a == "--truth") {
      o.truth = value();
    } else if (a == "--config") {
      o.config = value();
    } else if (a == "--out") {
      o.out_dir = value();
    } else if (a == "--overlay-every") {
      int_value(o.overlay_every, 0);
    } else if (a == "--max-overlays") {
      int_value(o.max_overlays, 0);
    } else if (a == "--no-pictures") {
      o.pictures = false;
    } else if (a == "--assume-grey") {
      o.yuyv_check = false;
    } else if (a == "--count-compute") {
      o.count_compute = true;
    } else if (a == "--quiet") {
      o.progress = false;
    } else if (!a.empty() && a[0] == '-') {
      (void)std::fprintf(stderr, "aarvis-replay: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    } else if (o.input.empty()) {
      o.input = a;
    } else {
      (void)std::fprintf(stderr, "aarvis-replay: one input only ('%s' and '%s')\n", o.input.c_str(),
                         a.c_str());
      return 2;
    }
  }
  if (!ro.dir.empty()) {
    if (!o.input.empty() || !o.raw_file.empty()) {
      (void)std::fprintf(stderr, "aarvis-replay: --recording takes no other input\n");
      return 2;
    }
    ro.config = o.config;
    ro.progress = o.progress;
    (void)std::signal(SIGINT, replay_on_signal);
    (void)std::signal(SIGTERM, replay_on_signal);
    return run_recording(ro);
  }
  if (!ro.can_log.empty()) {
    (void)std::fprintf(stderr, "aarvis-replay: --can-log is for --recording (the replay of frames "
                               "writes frames.csv)\n");
    return 2;
  }
  if (o.raw_file.empty() == o.input.empty()) {
    (void)std::fprintf(stderr,
                       "aarvis-replay: give a frame directory or --raw FILE (see --help)\n");
    return 2;
  }
  (void)std::signal(SIGINT, replay_on_signal);
  (void)std::signal(SIGTERM, replay_on_signal);
  try {
    const aarvis::replay::Result r = aarvis::replay::run(o);
    std::printf("\n== aarvis-replay summary ==\n%s",
                aarvis::replay::format_summary(r.summary).c_str());
    std::printf("wrote %s/frames.csv%s\n", o.out_dir.c_str(),
                o.pictures ? (", " + o.out_dir + "/report.md and " +
                              std::to_string(r.pictures.size()) + " pictures")
                                 .c_str()
                           : "");
    if (r.summary.interrupted) {
      (void)std::fprintf(stderr, "aarvis-replay: interrupted: the results cover %u of %u frames\n",
                         r.summary.frames - r.summary.not_reached, r.summary.frames);
      return 130;  // 128 + SIGINT, as a shell reports it
    }
  } catch (const aarvis::replay::Interrupted& e) {
    (void)std::fprintf(stderr, "aarvis-replay: %s: nothing written\n", e.what());
    return 130;
  } catch (const aarvis::replay::InputError& e) {
    (void)std::fprintf(stderr, "aarvis-replay: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    (void)std::fprintf(stderr, "aarvis-replay: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
