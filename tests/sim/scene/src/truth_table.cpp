#include "aarvis/sim/truth_table.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace aarvis::sim {

struct TruthTable::Impl {
  std::vector<double> t;
  std::vector<double> p;  // 3 per row
  std::string used;
};

TruthTable::TruthTable() : impl_(std::make_unique<Impl>()) {}
TruthTable::~TruthTable() = default;

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(0, 1);
    out.push_back(cell);
  }
  return out;
}
int find(const std::vector<std::string>& h, const std::string& name) {
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (h[i] == name) return static_cast<int>(i);
  }
  return -1;
}
}  // namespace

bool TruthTable::load(const char* path, io::ErrorText& error) {
  std::ifstream in(path);
  if (!in) {
    error.set("%s: cannot open", path);
    return false;
  }
  std::string line;
  if (!std::getline(in, line)) {
    error.set("%s: empty", path);
    return false;
  }
  const auto header = split(line);
  int ct = -1;
  for (const char* n : {"t_s", "time_s", "t", "time"}) {
    if (ct < 0) ct = find(header, n);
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
      impl_->used = std::string(pat[0]) + "," + pat[1] + "," + pat[2];
      break;
    }
  }
  if (ct < 0 || cx[0] < 0) {
    error.set("%s: no time or probe-frame position columns in the header", path);
    return false;
  }
  impl_->used = header[static_cast<std::size_t>(ct)] + "," + impl_->used;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const auto cells = split(line);
    double v[4];
    const int cols[4] = {ct, cx[0], cx[1], cx[2]};
    for (int i = 0; i < 4; ++i) {
      const auto c = static_cast<std::size_t>(cols[i]);
      char* end = nullptr;
      v[i] = c < cells.size() ? std::strtod(cells[c].c_str(), &end) : NAN;
      if (c >= cells.size() || end == cells[c].c_str()) {
        error.set("%s:%d: bad number in column %d", path, lineno, cols[i] + 1);
        return false;
      }
    }
    impl_->t.push_back(v[0]);
    for (int i = 1; i < 4; ++i) impl_->p.push_back(v[i]);
  }
  if (impl_->t.empty()) {
    error.set("%s: no rows", path);
    return false;
  }
  return true;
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

}  // namespace aarvis::sim
