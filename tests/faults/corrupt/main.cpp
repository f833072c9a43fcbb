// aarvis-corrupt: the corrupt-input catalogue's tool (docs/faults.md,
// "Corrupt-input catalogue"). Writes a copy of a rendered scenario with some
// frames altered, and checks a replay of it for hazardously misleading
// output.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "aarvis/io/pgm.hpp"
#include "aarvis/sim/truth_table.hpp"
#include "check.hpp"
#include "corrupt.hpp"

namespace fs = std::filesystem;
using aarvis::corrupt::Kind;

namespace {

void usage() {
  std::printf(
      "usage: aarvis-corrupt KIND --in SCEN --out DIR --frames A-B[,C-D...]\n"
      "                      [--seed N] [--amount X]\n"
      "       aarvis-corrupt --check FRAMES_CSV --frames A-B[,C-D...] [--kind NAME]\n"
      "                      [--alert-limit M] [--min-valid PERCENT] [--known-failing]\n"
      "  KIND --in SCEN --out DIR   copy the scenario directory SCEN (aarvis-sim) to the new\n"
      "                directory DIR and alter its frames A..B, C..D (frames/NNNNNN.pgm); the "
      "drogue's\n"
      "                box is SCEN/truth.csv's u_px, v_px, diameter_px; DIR/corrupt.txt says what\n"
      "  --seed N      the noise kinds' seed (default 1); --amount X the kind's parameter\n"
      "  --check F     read aarvis-replay's frames.csv F (replayed with --truth): print the\n"
      "                corrupted frames, the valid ones among them, hazardously misleading (HMI:\n"
      "                valid, |raw - truth| > the alert limit, default 0.25 m) and misleading\n"
      "                (valid, error > PL; only if F has pl_x_m,pl_y_m,pl_z_m) over the run and\n"
      "                the max error and the share of frames valid; exit 1 if any HMI or\n"
      "                misleading frame or fewer than PERCENT %% of the frames valid, unless\n"
      "                --known-failing (prints KNOWN-FAIL; ignored if AARVIS_CORRUPT_STRICT=1);\n"
      "                --kind NAME: the case's name in what is printed\n"
      "kinds:\n");
  for (const auto& k : aarvis::corrupt::kinds()) std::printf("  %-17s %s\n", k.name, k.what);
}

[[noreturn]] void bad_args(const std::string& what) {
  (void)std::fprintf(stderr, "aarvis-corrupt: %s (see --help)\n", what.c_str());
  std::exit(2);
}

unsigned long to_count(const std::string& opt, const std::string& s) {
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 10);
  if (s.empty() || s[0] == '-' || *end != '\0' || v > 100000000UL) {
    bad_args(opt + ": '" + s + "' is not a non-negative integer");
  }
  return v;
}

double to_number(const std::string& opt, const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    bad_args(opt + ": '" + s + "' is not a number");
  return v;
}

// --frames A-B[,C-D...]: windows in ascending order, disjoint.
struct Frames {
  std::vector<aarvis::corrupt::Window> windows;
  std::string text;
};
Frames to_frames(const std::string& s) {
  Frames r;
  r.text = s;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = std::min(s.find(',', at), s.size());
    const std::string w = s.substr(at, comma - at);
    const std::size_t dash = w.find('-');
    aarvis::corrupt::Window win;
    win.first = static_cast<std::uint32_t>(to_count("--frames", w.substr(0, dash)));
    win.last = dash == std::string::npos
                   ? win.first
                   : static_cast<std::uint32_t>(to_count("--frames", w.substr(dash + 1)));
    if (win.last < win.first) bad_args("--frames: '" + w + "': the last frame is before the first");
    if (!r.windows.empty() && win.first <= r.windows.back().last) {
      bad_args("--frames: '" + s + "': windows must be in ascending order and disjoint");
    }
    r.windows.push_back(win);
    at = comma + 1;
  }
  return r;
}

std::string frame_name(std::uint32_t f) {
  char b[32];
  (void)std::snprintf(b, sizeof b, "frames/%06u.pgm", f);
  return b;
}

aarvis::corrupt::Frame read_frame(const fs::path& p) {
  aarvis::corrupt::Frame f;
  f.px.resize(std::size_t{4096} * 4096);
  aarvis::io::ErrorText err;
  if (read_pgm(p.c_str(), f.px.data(), f.px.size(), f.width, f.height, err) !=
      aarvis::io::PgmStatus::Ok)
    throw std::runtime_error(err.c_str());
  f.px.resize(static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height));
  return f;
}

void write_frame(const fs::path& p, const aarvis::corrupt::Frame& f) {
  aarvis::io::ErrorText err;
  if (write_pgm(p.c_str(), aarvis::imaging::ConstImageU8(f.px.data(), f.width, f.height), err) !=
      aarvis::io::PgmStatus::Ok)
    throw std::runtime_error(err.c_str());
}

bool needs_box(Kind k) {
  return k == Kind::BoxNoise || k == Kind::HalfNoise || k == Kind::DuplicateDrogue ||
         k == Kind::RowShift || k == Kind::DeadBand || k == Kind::Glare;
}

int corrupt(const aarvis::corrupt::KindInfo& kind, const fs::path& in, const fs::path& out,
            const Frames& frames, std::uint64_t seed, double amount) {
  if (!fs::is_directory(in / "frames"))
    throw std::runtime_error(in.string() + ": no frames/ directory");
  if (fs::exists(out)) throw std::runtime_error(out.string() + ": exists (give a new directory)");
  const std::string truth_path = (in / "truth.csv").string();
  aarvis::sim::TruthTable truth;
  aarvis::io::ErrorText err;
  if (!truth.load(truth_path.c_str(), err, {"u_px", "v_px", "diameter_px"})) {
    throw std::runtime_error(err.c_str());
  }
  if (!truth.has_frames()) throw std::runtime_error(truth_path + ":1: no column 'frame'");
  if (needs_box(kind.kind)) {
    for (const char* c : {"u_px", "v_px", "diameter_px"}) {
      if (!truth.has_column(c)) {
        throw std::runtime_error(truth_path + ":1: no column '" + c + "' (the drogue's box)");
      }
    }
  }
  // Check every frame (and every splice source) before writing anything, so
  // bad input leaves no DIR.
  struct Job {
    std::uint32_t frame;
    std::uint32_t index;  // its place in its window (drift)
    fs::path source;      // the frame itself; splice, freeze: a frame from another time
    fs::path other;       // tear, ghost, interlace: the earlier frame blended in; else empty
  };
  // Frame f - d of the run (f + d if that is before 0), which must exist.
  auto offset_frame = [&](std::uint32_t f, long d, const char* what) {
    const long s = static_cast<long>(f) >= d ? static_cast<long>(f) - d : static_cast<long>(f) + d;
    fs::path p;
    if (s >= 0) p = in / frame_name(static_cast<std::uint32_t>(s));
    if (s < 0 || !fs::is_regular_file(p)) {
      throw std::runtime_error((in / frame_name(f)).string() + ": no frame " + std::to_string(d) +
                               " frames before or after it to " + what);
    }
    return p;
  };
  const long other_offset = aarvis::corrupt::other_frame_offset(kind.kind, amount);
  std::vector<Job> jobs;
  for (const aarvis::corrupt::Window& w : frames.windows) {
    for (std::uint32_t f = w.first; f <= w.last; ++f) {
      std::uint32_t k = 0;
      if (!fs::is_regular_file(in / frame_name(f)) || !truth.find_frame(f, k)) {
        throw std::runtime_error((in / frame_name(f)).string() +
                                 ": no such frame (or no truth.csv row for it)");
      }
      Job job{f, f - w.first, in / frame_name(f), {}};
      if (kind.kind == Kind::Splice) job.source = offset_frame(f, std::lround(amount), "splice in");
      if (kind.kind == Kind::Freeze) {
        // The buffer stuck on the last good frame: the one before the window.
        if (w.first == 0 || !fs::is_regular_file(in / frame_name(w.first - 1))) {
          throw std::runtime_error((in / frame_name(w.first)).string() +
                                   ": no frame before the window to freeze on");
        }
        job.source = in / frame_name(w.first - 1);
      }
      if (other_offset != 0) job.other = offset_frame(f, other_offset, "blend in");
      jobs.push_back(job);
    }
  }
  fs::create_directories(out.parent_path().empty() ? fs::path(".") : out.parent_path());
  try {
    fs::copy(in, out, fs::copy_options::recursive);
    for (const Job& job : jobs) {
      std::uint32_t k = 0;
      (void)truth.find_frame(job.frame, k);
      aarvis::corrupt::Context ctx;
      ctx.box = {truth.value(k, "u_px"), truth.value(k, "v_px"), truth.value(k, "diameter_px")};
      ctx.seed = seed;
      ctx.frame = job.frame;
      ctx.index = job.index;
      aarvis::corrupt::Frame other;
      if (!job.other.empty()) {
        other = read_frame(job.other);  // the original: earlier frames of the copy may be altered
        ctx.other = &other;
      }
      aarvis::corrupt::Frame frame = read_frame(job.source);
      aarvis::corrupt::apply(kind.kind, amount, ctx, frame);
      write_frame(out / frame_name(job.frame), frame);
    }
    std::ofstream note(out / "corrupt.txt");
    note << "kind " << kind.name << " (" << kind.what << ")\nframes " << frames.text << "\nseed "
         << seed << "\namount " << amount << "\nfrom " << in.string() << "\n";
    if (!note) throw std::runtime_error((out / "corrupt.txt").string() + ": cannot write");
  } catch (...) {
    // DIR is new (checked above): a half-written copy must not be replayed.
    std::error_code ec;
    (void)fs::remove_all(out, ec);
    throw;
  }
  std::printf("aarvis-corrupt: %s: frames %s of %s written to %s\n", kind.name, frames.text.c_str(),
              in.c_str(), out.c_str());
  return 0;
}

// "KIND: WHAT frames 21 22 40 ..." (the first 20), none if empty.
void list_frames(const std::string& kind, const char* what, const std::vector<std::uint32_t>& f) {
  if (f.empty()) return;
  std::string line = kind + ": " + what + " frames";
  for (std::size_t i = 0; i < f.size() && i < 20; ++i) line += " " + std::to_string(f[i]);
  if (f.size() > 20) line += " ...";
  std::printf("%s\n", line.c_str());
}

struct CheckOptions {
  double alert_limit_m = 0.25;
  double min_valid_percent = 0;  // availability: share of the run's frames valid
  bool known_failing = false;
};

int check(const std::string& csv, const Frames& frames, const std::string& kind,
          const CheckOptions& opt) {
  const aarvis::corrupt::CheckResult r =
      aarvis::corrupt::check_frames_csv(csv, frames.windows, opt.alert_limit_m);
  const aarvis::corrupt::Counts& c = r.corrupted;
  const aarvis::corrupt::Counts& run = r.run;
  const std::string mis = r.have_pl ? std::to_string(run.misleading) : "-";
  const std::string mis_c = r.have_pl ? std::to_string(c.misleading) : "-";
  const double available = 100.0 * run.valid / run.frames;
  std::printf(
      "%s: frames %s corrupted (%u rows), %u valid among them, HMI %u, misleading %s, max error "
      "%.3f m (frame %u)\n"
      "%s: whole run %u frames, %u valid (%.1f %%), HMI %u, misleading %s%s, max error %.3f m "
      "(frame %u)\n",
      kind.c_str(), frames.text.c_str(), c.frames, c.valid, c.hmi, mis_c.c_str(), c.max_error_m,
      c.max_error_frame, kind.c_str(), run.frames, run.valid, available, run.hmi, mis.c_str(),
      r.have_pl ? "" : " (no PL columns)", run.max_error_m, run.max_error_frame);
  list_frames(kind, "HMI", r.hmi_frames);
  list_frames(kind, "misleading", r.misleading_frames);
  const bool avail_ok = available >= opt.min_valid_percent;
  if (!avail_ok) {
    std::printf("%s: %.1f %% of the frames valid, under the %.1f %% required\n", kind.c_str(),
                available, opt.min_valid_percent);
  }
  // The output the FC steers on (DROGUE_POS), judged the same way.
  const aarvis::corrupt::CheckResult o =
      aarvis::corrupt::check_output_csv(csv, frames.windows, opt.alert_limit_m);
  std::printf(
      "%s: output (DROGUE_POS at its instant): %u of %u cycles valid, HMI %u (%u on corrupted "
      "frames), misleading %u, max error %.3f m (frame %u)\n",
      kind.c_str(), o.run.valid, o.run.frames, o.run.hmi, o.corrupted.hmi, o.run.misleading,
      o.run.max_error_m, o.run.max_error_frame);
  list_frames(kind, "output HMI", o.hmi_frames);
  list_frames(kind, "output misleading", o.misleading_frames);
  const bool pass = run.hmi == 0 && run.misleading == 0 && avail_ok && o.run.hmi == 0 &&
                    o.run.misleading == 0;
  const char* env = std::getenv("AARVIS_CORRUPT_STRICT");
  const bool strict = env != nullptr && *env != '\0' && *env != '0';
  const bool known = opt.known_failing && !strict;
  const char* verdict = pass ? "PASS" : known ? "KNOWN-FAIL" : "FAIL";
  // One line per case for before/after tables (grep CORRUPT|).
  std::printf(
      "CORRUPT|%s|corrupted %u|valid %u|HMI %u (%u on corrupted frames)|misleading %s (%s on "
      "corrupted frames)|max error %.1f cm|available %.1f %%|output HMI %u misleading %u max "
      "error %.1f cm|%s\n",
      kind.c_str(), c.frames, c.valid, run.hmi, c.hmi, mis.c_str(), mis_c.c_str(),
      100 * run.max_error_m, available, o.run.hmi, o.run.misleading, 100 * o.run.max_error_m,
      verdict);
  if (pass && opt.known_failing) {
    std::printf("%s passes: take it off AARVIS_CORRUPT_KNOWN_FAILING (tests/faults/corrupt)\n",
                kind.c_str());
  }
  return pass || known ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string kind_name;
  std::string in;
  std::string out;
  std::string csv;
  Frames frames;
  std::uint64_t seed = 1;
  double amount = 0;
  bool amount_given = false;
  CheckOptions check_opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) bad_args(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    }
    if (a == "--in") {
      in = value();
    } else if (a == "--out") {
      out = value();
    } else if (a == "--frames") {
      frames = to_frames(value());
    } else if (a == "--seed") {
      seed = to_count(a, value());
    } else if (a == "--amount") {
      amount = to_number(a, value());
      amount_given = true;
    } else if (a == "--check") {
      csv = value();
    } else if (a == "--kind") {
      kind_name = value();
    } else if (a == "--alert-limit") {
      check_opt.alert_limit_m = to_number(a, value());
    } else if (a == "--min-valid") {
      check_opt.min_valid_percent = to_number(a, value());
    } else if (a == "--known-failing") {
      check_opt.known_failing = true;
    } else if (!a.empty() && a[0] == '-') {
      bad_args("unknown option '" + a + "'");
    } else if (kind_name.empty()) {
      kind_name = a;
    } else {
      bad_args("one kind only ('" + kind_name + "' and '" + a + "')");
    }
  }
  if (frames.windows.empty()) bad_args("--frames A-B is required");
  try {
    if (!csv.empty()) {
      return check(csv, frames, kind_name.empty() ? "corrupt" : kind_name, check_opt);
    }
    if (kind_name.empty() || in.empty() || out.empty())
      bad_args("give KIND, --in SCEN and --out DIR");
    const aarvis::corrupt::KindInfo& kind = aarvis::corrupt::find_kind(kind_name);
    return corrupt(kind, in, out, frames, seed, amount_given ? amount : kind.default_amount);
  } catch (const std::invalid_argument& e) {
    bad_args(e.what());
  } catch (const std::exception& e) {
    (void)std::fprintf(stderr, "aarvis-corrupt: error: %s\n", e.what());
    return 1;
  }
}
