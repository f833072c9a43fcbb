#include "check.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace aarvis::corrupt {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  for (const char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back().push_back(c);
    }
  }
  return out;
}

int column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

void add(Counts& c, bool valid, bool hmi, bool misleading, double error, std::uint32_t frame) {
  ++c.frames;
  if (!valid) return;
  ++c.valid;
  c.hmi += hmi ? 1 : 0;
  c.misleading += misleading ? 1 : 0;
  if (error > c.max_error_m) {
    c.max_error_m = error;
    c.max_error_frame = frame;
  }
}

}  // namespace

bool in_windows(const std::vector<Window>& windows, std::uint32_t frame) {
  for (const Window& w : windows) {
    if (frame >= w.first && frame <= w.last) return true;
  }
  return false;
}

namespace {
// Which estimate a check judges: its valid flag, position, truth and PL columns.
struct View {
  const char* valid;
  const char* valid_alt;  // an older or hand-made file's name for it (nullptr: none)
  const char* estimate;   // prefix of <x|y|z>_m
  const char* truth;
  const char* pl;
  // The output's instant can lie past the truth's last sample (the run's
  // last frames): such a row is not judged, instead of an error.
  bool truth_may_end;
};
constexpr View kRaw{"raw_valid", "valid", "probe_", "true_", "pl_", false};
constexpr View kOutput{"filt_valid", nullptr, "filt_", "true_send_", "filt_pl_", true};

CheckResult check_view(const std::string& path, const std::vector<Window>& windows,
                       double alert_limit_m, const View& view);
}  // namespace

CheckResult check_frames_csv(const std::string& path, const std::vector<Window>& windows,
                             double alert_limit_m) {
  return check_view(path, windows, alert_limit_m, kRaw);
}

CheckResult check_output_csv(const std::string& path, const std::vector<Window>& windows,
                             double alert_limit_m) {
  return check_view(path, windows, alert_limit_m, kOutput);
}

namespace {
CheckResult check_view(const std::string& path, const std::vector<Window>& windows,
                       double alert_limit_m, const View& view) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty file, no header");
  const std::vector<std::string> header = split(line);
  auto need = [&](const std::string& name) {
    const int c = column(header, name);
    if (c < 0) throw std::runtime_error(path + ":1: no column '" + name + "' in the header");
    return c;
  };
  const int frame_col = need("frame");
  int valid_col = column(header, view.valid);
  if (valid_col < 0 && view.valid_alt != nullptr) valid_col = column(header, view.valid_alt);
  if (valid_col < 0) {
    throw std::runtime_error(path + ":1: no column '" + view.valid + "'" +
                             (view.valid_alt != nullptr ? std::string(" or '") + view.valid_alt + "'"
                                                        : std::string()));
  }
  const char* axes[3] = {"x", "y", "z"};
  int raw[3];
  int truth[3];
  int pl[3];
  CheckResult res;
  int pl_found = 0;
  for (int a = 0; a < 3; ++a) {
    raw[a] = need(std::string(view.estimate) + axes[a] + "_m");
    truth[a] = need(std::string(view.truth) + axes[a] + "_m");
    pl[a] = column(header, std::string(view.pl) + axes[a] + "_m");
    pl_found += pl[a] >= 0 ? 1 : 0;
  }
  if (pl_found != 0 && pl_found != 3) {
    throw std::runtime_error(path + ":1: some of " + view.pl + "x_m, " + view.pl + "y_m, " +
                             view.pl + "z_m but not all three");
  }
  res.have_pl = pl_found == 3;

  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = split(line);
    const std::string where = path + ":" + std::to_string(lineno);
    if (f.size() != header.size()) {
      throw std::runtime_error(where + ": " + std::to_string(f.size()) +
                               " fields, the header has " + std::to_string(header.size()));
    }
    // A number in column c; an empty cell is an undefined value (present = false).
    auto number = [&](int c, bool& present) {
      const std::string& s = f[static_cast<std::size_t>(c)];
      present = !s.empty();
      if (!present) return 0.0;
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end != s.c_str() + s.size() || !std::isfinite(v)) {
        throw std::runtime_error(where + ": column '" + header[static_cast<std::size_t>(c)] +
                                 "': '" + s + "' is not a finite number");
      }
      return v;
    };
    bool present = false;
    const double frame_v = number(frame_col, present);
    if (!present || frame_v < 0 || frame_v != std::floor(frame_v)) {
      throw std::runtime_error(where + ": column 'frame': not a frame number");
    }
    const auto frame = static_cast<std::uint32_t>(frame_v);
    bool valid = number(valid_col, present) != 0.0 && present;
    if (valid && view.truth_may_end) {
      bool have_truth = false;
      (void)number(truth[0], have_truth);
      if (!have_truth) valid = false;  // past the truth's end: not judged
    }
    double error = 0;
    bool misleading = false;
    if (valid) {
      double e2 = 0;
      for (int a = 0; a < 3; ++a) {
        bool have_raw = false;
        bool have_truth = false;
        const double e = number(raw[a], have_raw) - number(truth[a], have_truth);
        if (!have_raw) {
          throw std::runtime_error(where + ": valid, but '" +
                                   header[static_cast<std::size_t>(raw[a])] + "' is empty");
        }
        if (!have_truth) {
          throw std::runtime_error(where + ": valid, but no truth ('" +
                                   header[static_cast<std::size_t>(truth[a])] +
                                   "' is empty): replay with --truth");
        }
        e2 += e * e;
        if (res.have_pl) {
          bool have_pl = false;
          const double bound = number(pl[a], have_pl);
          misleading = misleading || !have_pl || std::fabs(e) > bound;
        }
      }
      error = std::sqrt(e2);
    }
    const bool hmi = valid && error > alert_limit_m;
    add(res.run, valid, hmi, misleading, error, frame);
    if (hmi) res.hmi_frames.push_back(frame);
    if (valid && misleading) res.misleading_frames.push_back(frame);
    if (in_windows(windows, frame)) add(res.corrupted, valid, hmi, misleading, error, frame);
  }
  if (res.corrupted.frames == 0) {
    throw std::runtime_error(path + ": no row of the corrupted frames");
  }
  return res;
}
}  // namespace

}  // namespace aarvis::corrupt
