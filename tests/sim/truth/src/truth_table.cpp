#include "aarvis/sim/truth_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace aarvis::sim {

struct TruthTable::Impl {
  std::vector<double> t;
  std::vector<double> p;  // 3 per row
  std::string used;
  bool has_frames = false;
  std::map<std::uint32_t, std::uint32_t> frame_row;  // frame -> row
  std::vector<int> line_of_row;                      // file line of each row (errors)
  std::vector<std::string> extra_names;              // extra columns found in the header
  std::vector<double> extra;                         // extra_names.size() per row
};

TruthTable::TruthTable() : impl_(std::make_unique<Impl>()) {}
TruthTable::~TruthTable() = default;

namespace {
// Every field of a CSV line (an empty one too), trimmed of spaces and '\r'.
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  auto push = [&] {
    while (!cur.empty() && (cur.back() == '\r' || cur.back() == ' ')) cur.pop_back();
    std::size_t b = 0;
    while (b < cur.size() && cur[b] == ' ') ++b;
    out.push_back(cur.substr(b));
    cur.clear();
  };
  for (const char c : line) {
    if (c == ',') {
      push();
    } else {
      cur.push_back(c);
    }
  }
  push();
  return out;
}
int find(const std::vector<std::string>& h, const std::string& name) {
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (h[i] == name) return static_cast<int>(i);
  }
  return -1;
}
bool blank(const std::string& line) { return line.empty() || line == "\r" || line[0] == '#'; }

// A decimal real as the simulator writes it: [+-]digits[.digits][e[+-]digits],
// finite and within double's range. strtod alone would also take hex
// ("0x1p3"), "inf"/"nan", leading tabs, and turn 1e-400 into 0 or 1e400 into
// HUGE_VAL (errno ERANGE): all refused here.
bool parse_real(const std::string& s, double& v) {
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

// A frame index: decimal digits only, at most UINT32_MAX (4294967295), so
// 4294967296 is refused rather than wrapped to 0.
bool parse_frame(const std::string& s, std::uint32_t& f) {
  if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
  if (v > 0xFFFFFFFFULL) return false;
  f = static_cast<std::uint32_t>(v);
  return true;
}
}  // namespace

TruthLoad TruthTable::read(const char* path, io::ErrorText& error,
                           std::initializer_list<const char*> extra) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  std::ifstream in(path);
  if (!in) {
    error.set("%s: cannot open", path);
    return TruthLoad::Error;
  }
  std::string line;
  if (!std::getline(in, line)) {
    error.set("%s:1: empty file (no header)", path);
    return TruthLoad::Error;
  }
  const auto header = split(line);
  int ct = -1;
  for (const char* n : {"t_s", "time_s", "t", "time"}) {
    if (ct < 0) ct = find(header, n);
  }
  if (ct < 0) {
    error.set("%s:1: no time column (t_s, time_s, t or time) in the header", path);
    return TruthLoad::Error;
  }
  const char* patterns[][3] = {{"x_probe", "y_probe", "z_probe"},
                               {"x_probe_m", "y_probe_m", "z_probe_m"},
                               {"probe_x", "probe_y", "probe_z"},
                               {"probe_x_m", "probe_y_m", "probe_z_m"},
                               {"px", "py", "pz"},
                               {"x", "y", "z"}};
  int cx[3] = {-1, -1, -1};
  for (const auto& pat : patterns) {
    const int a = find(header, pat[0]);
    const int b = find(header, pat[1]);
    const int c = find(header, pat[2]);
    if (a >= 0 && b >= 0 && c >= 0) {
      cx[0] = a;
      cx[1] = b;
      cx[2] = c;
      m.used = std::string(pat[0]) + "," + pat[1] + "," + pat[2];
      break;
    }
  }
  if (cx[0] < 0) {
    error.set(
        "%s:1: no probe-frame position columns in the header (x_probe_m, y_probe_m, z_probe_m; "
        "or x_probe, probe_x, probe_x_m, px, x and their y, z)",
        path);
    return TruthLoad::Error;
  }
  m.used = header[static_cast<std::size_t>(ct)] + "," + m.used;
  const int cf = find(header, "frame");
  m.has_frames = cf >= 0;
  std::vector<int> ce;
  for (const char* n : extra) {
    const int c = find(header, n);
    if (c >= 0) {
      m.extra_names.emplace_back(n);
      ce.push_back(c);
    }
  }
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (blank(line)) continue;
    const auto cells = split(line);
    if (cells.size() != header.size()) {
      error.set("%s:%d: %zu fields, the header has %zu", path, lineno, cells.size(), header.size());
      return TruthLoad::Error;
    }
    bool ok = true;
    auto num = [&](int c) -> double {
      const std::string& s = cells[static_cast<std::size_t>(c)];
      double v = 0.0;
      if (ok && !parse_real(s, v)) {
        error.set("%s:%d: column '%s': '%s' is not a number", path, lineno,
                  header[static_cast<std::size_t>(c)].c_str(), s.c_str());
        ok = false;
      }
      return v;
    };
    const auto k = static_cast<std::uint32_t>(m.t.size());
    if (cf >= 0) {
      const std::string& s = cells[static_cast<std::size_t>(cf)];
      std::uint32_t fr = 0;
      if (!parse_frame(s, fr)) {
        error.set("%s:%d: frame '%s' is not a frame index (0 .. 4294967295)", path, lineno,
                  s.c_str());
        return TruthLoad::Error;
      }
      // A repeated frame would silently replace the first row's truth.
      const auto seen = m.frame_row.emplace(fr, k);
      if (!seen.second) {
        error.set("%s:%d: frame %u repeats (first on line %d)", path, lineno, fr,
                  m.line_of_row[seen.first->second]);
        return TruthLoad::Error;
      }
    }
    const double t = num(ct);
    double xyz[3];
    for (int i = 0; i < 3; ++i) xyz[i] = num(cx[i]);
    for (const int c : ce) m.extra.push_back(num(c));
    if (!ok) return TruthLoad::Error;
    // at_time() searches the times in order: a row earlier than the one
    // before it would interpolate the wrong rows.
    if (!m.t.empty() && t < m.t.back()) {
      error.set("%s:%d: column '%s': time %s is before the previous row's (line %d)", path,
                lineno, header[static_cast<std::size_t>(ct)].c_str(),
                cells[static_cast<std::size_t>(ct)].c_str(), m.line_of_row.back());
      return TruthLoad::Error;
    }
    m.line_of_row.push_back(lineno);
    m.t.push_back(t);
    for (const double v : xyz) m.p.push_back(v);
  }
  if (m.t.empty()) {
    error.set("%s: no rows", path);
    return TruthLoad::NoRows;
  }
  return TruthLoad::Ok;
}

bool TruthTable::load(const char* path, io::ErrorText& error,
                      std::initializer_list<const char*> extra) {
  return read(path, error, extra) == TruthLoad::Ok;
}

std::uint32_t TruthTable::rows() const noexcept {
  return static_cast<std::uint32_t>(impl_->t.size());
}

bool TruthTable::row(std::uint32_t k, double xyz[3]) const noexcept {
  if (k >= rows()) return false;
  for (std::size_t i = 0; i < 3; ++i) xyz[i] = impl_->p[static_cast<std::size_t>(k) * 3U + i];
  return true;
}

bool TruthTable::at_time(double t_s, double xyz[3]) const noexcept {
  const auto& t = impl_->t;
  if (t.empty()) return false;
  const double tt = t.front() + t_s;
  if (tt < t.front() || tt > t.back()) return false;
  std::size_t lo = 0;
  std::size_t hi = t.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (t[mid] <= tt ? lo : hi) = mid;
  }
  const double span = t[hi] - t[lo];
  const double a = span > 0.0 ? (tt - t[lo]) / span : 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    xyz[i] = impl_->p[3 * lo + i] * (1.0 - a) + impl_->p[3 * hi + i] * a;
  }
  return true;
}

const char* TruthTable::columns() const noexcept { return impl_->used.c_str(); }

bool TruthTable::has_frames() const noexcept { return impl_->has_frames; }

bool TruthTable::find_frame(std::uint32_t frame, std::uint32_t& k) const noexcept {
  const auto it = impl_->frame_row.find(frame);
  if (it == impl_->frame_row.end()) return false;
  k = it->second;
  return true;
}

bool TruthTable::has_column(const char* name) const noexcept {
  for (const std::string& n : impl_->extra_names) {
    if (n == name) return true;
  }
  return false;
}

double TruthTable::value(std::uint32_t k, const char* name) const noexcept {
  const std::size_t n = impl_->extra_names.size();
  for (std::size_t c = 0; c < n; ++c) {
    if (impl_->extra_names[c] == name && k < rows()) {
      return impl_->extra[static_cast<std::size_t>(k) * n + c];
    }
  }
  return std::nan("");
}

}  // namespace aarvis::sim
