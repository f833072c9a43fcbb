// aarvis-replay's pictures and report: overlays, gnuplot plots, report.md.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "integrity_report.hpp"
#include "aarvis/png/png_writer.hpp"
#include "steps.hpp"

extern "C" char** environ;  // NOLINT(readability-redundant-declaration)

namespace aarvis::replay {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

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
  if (s.have_truth) {
    for (const char* f : {"stanford.dat", "stanford.gp", "stanford.png", "stanford_output.dat",
                          "stanford_output.gp", "stanford_output.png"}) {
      (void)out.add(f);
    }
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
  if (s.have_truth) {
    run_gnuplot(write_stanford(res.rows, s.integrity, out.dir(), StanfordOf::Measurements), notes);
    run_gnuplot(write_stanford(res.rows, s.output, out.dir(), StanfordOf::Output), notes);
  }
  for (const char* p : {"criteria.png", "position.png", "stanford.png", "stanford_output.png"}) {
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
  if (s.have_truth) {
    md << "\n" << output_integrity_markdown(s.output) << "\n" << integrity_markdown(s.integrity);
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

}  // namespace aarvis::replay
