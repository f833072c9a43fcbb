#include "integrity_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace aarvis::replay {
namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  return v[std::min(i, v.size() - 1)];
}

bool has_truth(const FrameRow& r) { return r.measured && r.truth_valid; }

// One frame into the regions: `valid` the flag, `have_pl` a bound computed,
// err and pl per axis.
void tally(IntegrityCounts& c, std::vector<double> (&pls)[3], bool valid, bool have_pl,
           const double (&err)[3], const double* pl) {  // pl: 3 axes
  ++c.with_truth;
  const double worst = std::max({err[0], err[1], err[2]});
  if (!have_pl) {
    ++c.refused;
    if (worst > c.alert_limit_m) ++c.refused_over_alert;
    return;
  }
  if (!valid) {
    bool over = false;
    for (int a = 0; a < 3; ++a) over = over || pl[a] > c.alert_limit_m;
    if (over) ++c.unavailable;
    return;
  }
  ++c.valid;
  bool mis = false;
  for (int a = 0; a < 3; ++a) {
    pls[a].push_back(pl[a]);
    if (err[a] > pl[a]) {
      ++c.misleading_axis[a];
      mis = true;
    }
  }
  if (mis) ++c.misleading;
  if (worst > c.alert_limit_m) ++c.hazardous;
  if (!mis) ++c.nominal;
}

bool in_view(const FrameRow& r) {
  return r.truth_valid && r.frac_inside >= 0.5 && r.centre_visible != 0;
}

void finish(IntegrityCounts& c, std::vector<double> (&pls)[3]) {
  for (int a = 0; a < 3; ++a) {
    c.pl_median_m[a] = quantile(pls[a], 0.5);
    c.pl_p99_m[a] = quantile(pls[a], 0.99);
  }
}

}  // namespace

namespace {
// One pass of the regions over the rows for one view of them: `view(r, err,
// valid, have_pl, pl)` says whether r is judged (an estimate with truth),
// fills its |error| per axis, its flag and its PL; `available(r)` is its
// valid flag for the availability over in-view frames.
template <typename View, typename Available>
IntegrityCounts count_view(const std::vector<FrameRow>& rows, double alert_limit_m, View view,
                           Available available) {
  IntegrityCounts c;
  c.alert_limit_m = alert_limit_m;
  std::vector<double> pls[3];
  for (const FrameRow& r : rows) {
    if (in_view(r)) {
      ++c.in_view;
      if (available(r)) ++c.available;
    }
    double err[3];
    bool valid = false;
    bool have_pl = false;
    const double* pl = nullptr;
    if (!view(r, err, valid, have_pl, pl)) continue;
    tally(c, pls, valid, have_pl, err, pl);
  }
  finish(c, pls);
  return c;
}
}  // namespace

namespace {
// The two views of a row (count_view's `view`): the measurement
// (DROGUE_RAW: raw estimate, its PL and flag, truth at the exposure) and the
// output (DROGUE_POS: the filtered estimate at its send instant, its PL and
// flag, truth at that instant: every cycle with an estimate and truth).
bool raw_view(const FrameRow& r, double (&err)[3], bool& valid, bool& have_pl, const double*& pl) {
  if (!has_truth(r)) return false;
  for (int a = 0; a < 3; ++a) err[a] = std::fabs(r.raw_m[a] - r.truth_m[a]);
  valid = r.raw_valid;
  have_pl = r.pl_valid;
  pl = r.pl_m;
  return true;
}

bool output_view(const FrameRow& r, double (&err)[3], bool& valid, bool& have_pl,
                 const double*& pl) {
  if (!r.have_filt_pl || !r.truth_send_valid) return false;
  for (int a = 0; a < 3; ++a) err[a] = std::fabs(r.filt_m[a] - r.truth_send_m[a]);
  valid = r.filtered_valid;
  have_pl = true;
  pl = r.filt_pl_m;
  return true;
}
}  // namespace

IntegrityCounts count_integrity(const std::vector<FrameRow>& rows, double alert_limit_m) {
  return count_view(rows, alert_limit_m, raw_view, [](const FrameRow& r) { return r.raw_valid; });
}

IntegrityCounts count_output_integrity(const std::vector<FrameRow>& rows, double alert_limit_m) {
  return count_view(rows, alert_limit_m, output_view,
                    [](const FrameRow& r) { return r.filtered_valid; });
}

std::string format_integrity(const IntegrityCounts& c) {
  char b[400];
  (void)std::snprintf(b, sizeof b,
                      "integrity (alert limit %.2f m): valid %u, misleading %u, hazardously "
                      "misleading %u, unavailable (PL > limit) %u, refused by a check %u (%u of "
                      "them off by more than the limit); availability %.1f %% of %u in view; "
                      "PL x/y/z median %.1f/%.1f/%.1f cm, p99 %.1f/%.1f/%.1f cm",
                      c.alert_limit_m, c.valid, c.misleading, c.hazardous, c.unavailable,
                      c.refused, c.refused_over_alert, 100.0 * c.availability(), c.in_view,
                      100 * c.pl_median_m[0], 100 * c.pl_median_m[1], 100 * c.pl_median_m[2],
                      100 * c.pl_p99_m[0], 100 * c.pl_p99_m[1], 100 * c.pl_p99_m[2]);
  return b;
}

std::string format_output_integrity(const IntegrityCounts& c) {
  char b[400];
  (void)std::snprintf(b, sizeof b,
                      "output integrity (DROGUE_POS against truth at its instant): valid %u, "
                      "misleading %u, hazardously misleading %u, not valid with PL > limit %u; "
                      "availability %.1f %% of %u in view; PL x/y/z median %.1f/%.1f/%.1f cm, "
                      "p99 %.1f/%.1f/%.1f cm",
                      c.valid, c.misleading, c.hazardous, c.unavailable,
                      100.0 * c.availability(), c.in_view, 100 * c.pl_median_m[0],
                      100 * c.pl_median_m[1], 100 * c.pl_median_m[2], 100 * c.pl_p99_m[0],
                      100 * c.pl_p99_m[1], 100 * c.pl_p99_m[2]);
  return b;
}

namespace {
// The regions' table and the PL figures, shared by both sections; `what` is
// "frames" (measurements) or "cycles" (the output).
std::string regions_table(const IntegrityCounts& c, const char* what, const char* refused_row) {
  char b[900];
  (void)std::snprintf(
      b, sizeof b,
      "| region | %s |\n|---|---|\n"
      "| valid, error within PL (nominal) | %u |\n"
      "| valid, error above PL (misleading) | %u (x %u, y %u, z %u) |\n"
      "| valid, error above the alert limit (hazardously misleading) | %u |\n"
      "| not valid, PL above the alert limit (unavailable) | %u |\n%s\n",
      what, c.nominal, c.misleading, c.misleading_axis[0], c.misleading_axis[1],
      c.misleading_axis[2], c.hazardous, c.unavailable, refused_row);
  return b;
}

std::string pl_figures(const IntegrityCounts& c, const char* what) {
  char b[200];
  (void)std::snprintf(b, sizeof b,
                      "PL of valid %s, median x/y/z %.1f / %.1f / %.1f cm, p99 %.1f / %.1f / "
                      "%.1f cm.\n",
                      what, 100 * c.pl_median_m[0], 100 * c.pl_median_m[1],
                      100 * c.pl_median_m[2], 100 * c.pl_p99_m[0], 100 * c.pl_p99_m[1],
                      100 * c.pl_p99_m[2]);
  return b;
}
}  // namespace

std::string output_integrity_markdown(const IntegrityCounts& c) {
  char b[600];
  (void)std::snprintf(
      b, sizeof b,
      "## Integrity of the output (DROGUE_POS)\n\n"
      "What the flight controller steers on: the filtered estimate at its instant (the send "
      "time), its protection level (DROGUE_INTEGRITY) and its Valid flag, against the truth "
      "at that instant. Cycles with an estimate and truth: %u.\n\n",
      c.with_truth);
  char a[200];
  (void)std::snprintf(a, sizeof a,
                      "Availability of the output: %.1f %% (%u valid of %u frames in view). ",
                      100.0 * c.availability(), c.available, c.in_view);
  return std::string(b) + regions_table(c, "cycles", "") + a + pl_figures(c, "cycles") +
         "\n![Stanford plot of the output](stanford_output.png)\n\n"
         "`stanford_output.png`: the same plot for DROGUE_POS, one point per axis and cycle "
         "with a PL (valid or not).\n";
}

std::string integrity_markdown(const IntegrityCounts& c) {
  char b[200];
  (void)std::snprintf(b, sizeof b,
                      "## Integrity of the measurements (DROGUE_RAW; docs/integrity.md)\n\n"
                      "Alert limit %.2f m. Measured frames with truth: %u.\n\n",
                      c.alert_limit_m, c.with_truth);
  char refused[160];
  (void)std::snprintf(refused, sizeof refused,
                      "| refused by a check (no PL) | %u, %u of them off by more than the alert "
                      "limit |\n",
                      c.refused, c.refused_over_alert);
  char a[200];
  (void)std::snprintf(a, sizeof a,
                      "Availability: %.1f %% (%u valid of %u frames with the centre in view and "
                      "at least half the drogue inside). ",
                      100.0 * c.availability(), c.available, c.in_view);
  return std::string(b) + regions_table(c, "frames", refused) + a + pl_figures(c, "frames") +
         "\n![Stanford plot](stanford.png)\n\n"
         "`stanford.png`: |error| against the protection level per axis; left of the vertical "
         "line and under the diagonal is nominal, above the diagonal misleading, above the "
         "horizontal line hazardously misleading, right of the vertical line unavailable.\n";
}

std::string write_stanford(const std::vector<FrameRow>& rows, const IntegrityCounts& c,
                           const std::string& out_dir, StanfordOf of) {
  const bool output = of == StanfordOf::Output;
  const std::string base = output ? "stanford_output" : "stanford";
  const std::string dat = out_dir + "/" + base + ".dat";
  std::ofstream d(dat);
  if (!d) throw InputError(dat + ": cannot write");
  d << "# frame valid pl_x err_x pl_y err_y pl_z err_z (m)\n";
  for (const FrameRow& r : rows) {
    double err[3];
    bool valid = false;
    bool have_pl = false;
    const double* pl = nullptr;
    const bool judged = output ? output_view(r, err, valid, have_pl, pl)
                               : raw_view(r, err, valid, have_pl, pl);
    if (!judged || !have_pl) continue;
    d << r.frame << ' ' << (valid ? 1 : 0);
    for (int a = 0; a < 3; ++a) d << ' ' << pl[a] << ' ' << err[a];
    d << '\n';
  }
  if (!d) throw InputError(dat + ": write failed");
  std::string gp = out_dir + "/" + base + ".gp";
  std::ofstream g(gp);
  if (!g) throw InputError(gp + ": cannot write");
  const double al = c.alert_limit_m;
  // gnuplot runs elsewhere: absolute paths, as the other plots.
  const std::string abs = std::filesystem::absolute(out_dir).string();
  g << "set terminal pngcairo size 900,700 noenhanced\nset output '" << abs << "/" << base
    << ".png'\n"
    << "set title 'Stanford plot" << (output ? " of the output (DROGUE_POS)" : "")
    << ": |error| vs protection level (AL " << al << " m)'\n"
    << "set xlabel 'protection level [m]'\nset ylabel '|error| [m]'\n"
    << "set logscale xy\nset xrange [0.001:" << 4 * al << "]\nset yrange [0.0001:" << 4 * al
    << "]\nset key top left\n"
    << "set arrow from " << al << ",0.0001 to " << al << "," << 4 * al << " nohead dt 2\n"
    << "set arrow from 0.001," << al << " to " << 4 * al << "," << al << " nohead dt 2\n"
    << "plot x title 'error = PL' lw 1 lc rgb 'black', "
    << "'" << abs << "/" << base << ".dat' using 3:4 title 'x' pt 7 ps 0.3, "
    << "'' using 5:6 title 'y' pt 7 ps 0.3, '' using 7:8 title 'z' pt 7 ps 0.3\n";
  if (!g) throw InputError(gp + ": write failed");
  return gp;
}

}  // namespace aarvis::replay
