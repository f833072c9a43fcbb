#include "aarvis/app/options.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "aarvis/version/version.hpp"

namespace aarvis::app {

namespace {

// The longest --duration: 30 days. Longer would overflow nothing yet, but no
// run is that long, and 1e300 used to become "cycles 0" and exit 0.
constexpr double kMaxDurationS = 30.0 * 86400.0;

void usage() noexcept {
  std::printf(
      "usage: aarvis-fw --board host-sim --scenario DIR|NAME [--config FILE] [--lockstep]\n"
      "                 [--can-log FILE] [--can-in FILE] [--duration SECONDS] [--quiet]\n"
      "       aarvis-fw --board arm64-mc [--config FILE] [--duration SECONDS] [--no-rt] [--quiet]\n"
      "  --board     host-sim (simulator) or arm64-mc (V4L2/libcamera, SocketCAN, bsp/arm64-mc);\n"
      "              each board has its own aarvis-fw (build/<preset>/bsp/<board>/aarvis-fw)\n"
      "  --scenario  an aarvis-sim scenario directory, or a name (light, moderate, ...)\n"
      "              rendered with aarvis-sim into build/scenarios/NAME if not there yet\n"
      "  --config    board configuration (default bsp/<board>/config.toml)\n"
      "  --lockstep  virtual time: run as fast as possible, deterministically\n"
      "  --can-log   where the candump -l log of every sent frame goes\n"
      "              (default aarvis-fw.candump.log)\n"
      "  --can-in    COMMAND / TIME_SYNC frames to receive, candump -l format (file or FIFO)\n"
      "  --faults    host-sim: inject the faults of this script (docs/faults.md)\n"
      "  --duration  stop after this many seconds of (board) time (at most 2592000 = 30 days)\n"
      "  --no-rt     real-time clock without SCHED_FIFO / mlockall\n");
}

}  // namespace

int parse_options(int argc, char** argv, Options& out, io::ErrorText& error) noexcept {
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has_value = i + 1 < argc;
    auto value = [&](const char*& dst) -> bool {
      if (!has_value) {
        error.set("%s needs a value", a);
        return false;
      }
      dst = argv[++i];
      // Every value is a name or a path: "" would name nothing (a log
      // "written to " nowhere).
      if (dst[0] == '\0') {
        error.set("%s: empty value (a file, directory or name is needed)", a);
        return false;
      }
      return true;
    };
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      usage();
      return 2;
    }
    if (std::strcmp(a, "--version") == 0) {
      std::printf("aarvis-fw %s\n", version::kText);
      return 2;
    }
    if (std::strcmp(a, "--lockstep") == 0) {
      out.lockstep = true;
    } else if (std::strcmp(a, "--quiet") == 0) {
      out.quiet = true;
    } else if (std::strcmp(a, "--no-rt") == 0) {
      out.realtime_priority = false;
    } else if (std::strcmp(a, "--board") == 0) {
      if (!value(out.board)) return 1;
    } else if (std::strcmp(a, "--scenario") == 0) {
      if (!value(out.scenario)) return 1;
    } else if (std::strcmp(a, "--config") == 0) {
      if (!value(out.config)) return 1;
    } else if (std::strcmp(a, "--can-log") == 0) {
      if (!value(out.can_log)) return 1;
    } else if (std::strcmp(a, "--can-in") == 0) {
      if (!value(out.can_in)) return 1;
    } else if (std::strcmp(a, "--faults") == 0) {
      if (!value(out.faults)) return 1;
    } else if (std::strcmp(a, "--duration") == 0) {
      const char* v = nullptr;
      if (!value(v)) return 1;
      char* end = nullptr;
      out.duration_s = std::strtod(v, &end);
      if (end == v || *end != '\0' || !std::isfinite(out.duration_s) || out.duration_s <= 0.0) {
        error.set("--duration: '%s' is not a positive number of seconds", v);
        return 1;
      }
      if (out.duration_s > kMaxDurationS) {
        error.set("--duration: %s s is out of range (0, %.0f] s (30 days)", v, kMaxDurationS);
        return 1;
      }
    } else {
      error.set("unknown option '%s' (see --help)", a);
      return 1;
    }
  }
  return 0;
}

}  // namespace aarvis::app
