#include "aarvis/sim/scenario_writer.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "aarvis/io/pgm.hpp"
#include "aarvis/sim/calib_yaml.hpp"
#include "aarvis/sim/drogue_edges.hpp"

namespace aarvis::sim {
namespace {

namespace fs = std::filesystem;

void write_pgm_or_throw(const fs::path& path, imaging::ConstImageU8 image) {
  io::ErrorText err;
  if (io::write_pgm(path.c_str(), image, err) != io::PgmStatus::Ok) {
    throw std::runtime_error(err.empty() ? path.string() + ": cannot write" : err.c_str());
  }
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
}

std::string approach_csv(const ApproachRun& run) {
  std::ostringstream os;
  os << "frame,t_s,tip_x_m,tip_y_m,tip_z_m,ref_x_m,ref_y_m,ref_z_m,roll_deg,pitch_deg,yaw_deg,"
        "gust_u_mps,gust_v_mps,gust_w_mps,elevator_rad,aileron_rad,rudder_rad,throttle,"
        "waypoint,contact\n";
  char buf[512];
  constexpr double kDeg = 180.0 / M_PI;
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const ApproachSample& s = run.samples[i];
    const int n = std::snprintf(
        buf, sizeof buf,
        "%zu,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,"
        "%.5f,%d,%d\n",
        i, s.t_s, s.tip_m.x(), s.tip_m.y(), s.tip_m.z(), s.reference_m.x(), s.reference_m.y(),
        s.reference_m.z(), s.euler_rad(0) * kDeg, s.euler_rad(1) * kDeg, s.euler_rad(2) * kDeg,
        s.gust_mps(0), s.gust_mps(1), s.gust_mps(2), s.input(0), s.input(1), s.input(2), s.input(3),
        s.waypoint, s.contact ? 1 : 0);
    if (n > 0) os.write(buf, n);
  }
  return os.str();
}

constexpr const char* kMarker = "aarvis-sim scenario directory";
// Top-level files every run may write (approach.csv only for approaches).
constexpr const char* kTopFiles[] = {"truth.csv",  "approach.csv",        "probe_mask.pgm",
                                     "calib.yaml", "drogue_model.toml",   "templates/index.csv",
                                     "scenario.txt"};

std::string frame_name(int i) {
  char name[32];
  (void)std::snprintf(name, sizeof name, "%06d.pgm", i);
  return name;
}

// The files (relative paths) an earlier aarvis-sim run wrote into dir, from
// its scenario.txt (frames: N) and templates/index.csv (file column). Throws
// if dir holds something else: aarvis-sim never deletes what it did not
// write, and never leaves a folder mixing two runs.
std::set<std::string> previous_output(const fs::path& dir, const std::string& directory) {
  std::ifstream txt(dir / "scenario.txt");
  std::string line;
  const std::string hint =
      ": aarvis-sim writes only into a new folder, an empty one or one it wrote before "
      "(an interrupted run leaves no scenario.txt: delete that folder yourself)";
  if (!txt || !std::getline(txt, line) || line != kMarker) {
    throw std::runtime_error(directory + ": the folder is not empty and not an aarvis-sim output (" +
                             (dir / "scenario.txt").string() + " missing or not aarvis-sim's)" +
                             hint);
  }
  long frames = -1;
  while (std::getline(txt, line)) {
    if (line.rfind("frames: ", 0) == 0) {
      char* end = nullptr;
      frames = std::strtol(line.c_str() + 8, &end, 10);
      if (*end != '\0' || frames < 0 || frames > 1'000'000) frames = -1;
      break;
    }
  }
  if (frames < 0) {
    throw std::runtime_error((dir / "scenario.txt").string() +
                             ": no valid 'frames: N' line, so what the earlier run wrote is unknown" +
                             hint);
  }
  std::set<std::string> files(std::begin(kTopFiles), std::end(kTopFiles));
  for (long i = 0; i < frames; ++i) files.insert("frames/" + frame_name(static_cast<int>(i)));
  std::ifstream index(dir / "templates" / "index.csv");
  if (index && std::getline(index, line)) {
    while (std::getline(index, line)) {
      const std::string name = line.substr(0, line.find(','));
      if (!name.empty() && name.find('/') == std::string::npos && name != "." && name != "..") {
        files.insert("templates/" + name);
      }
    }
  }
  // The firmware plays every frame in frames/ and loads every .pgm in
  // templates/: anything else there would join the new run.
  for (const char* sub : {"frames", "templates"}) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(dir / sub, ec))) continue;
    if (!fs::is_directory(fs::symlink_status(dir / sub, ec))) {
      throw std::runtime_error((dir / sub).string() + ": not a directory" + hint);
    }
    for (const auto& e : fs::directory_iterator(dir / sub)) {
      const std::string rel = std::string(sub) + "/" + e.path().filename().string();
      if (files.count(rel) == 0 || !e.is_regular_file()) {
        throw std::runtime_error(e.path().string() +
                                 ": not written by aarvis-sim (the earlier run there wrote " +
                                 std::to_string(frames) +
                                 " frames and the templates in templates/index.csv): move it "
                                 "away; aarvis-sim replaces only its own files");
      }
    }
  }
  return files;
}

// What an earlier aarvis-sim run wrote into dir (nothing if dir is new or
// empty); throws if aarvis-sim may not write there.
std::set<std::string> earlier_files(const fs::path& dir, const std::string& directory) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) return {};
  if (!fs::is_directory(st)) throw std::runtime_error(directory + ": exists and is not a directory");
  if (fs::is_empty(dir, ec)) return {};
  return previous_output(dir, directory);
}

// Makes dir ready for a new run: creates it, or removes exactly the files an
// earlier aarvis-sim run wrote there (foreign files at the top level stay).
// Returns how many files were removed.
int prepare_directory(const fs::path& dir, const std::string& directory) {
  const std::set<std::string> files = earlier_files(dir, directory);
  std::error_code ec;
  int removed = 0;
  // scenario.txt first: from here on the folder is an unfinished run.
  if (files.count("scenario.txt") != 0 && fs::remove(dir / "scenario.txt", ec)) ++removed;
  for (const std::string& f : files) {
    if (f == "scenario.txt") continue;
    if (fs::remove(dir / f, ec)) ++removed;
    if (ec) throw std::runtime_error((dir / f).string() + ": cannot remove: " + ec.message());
  }
  fs::create_directories(dir / "frames", ec);
  if (ec) throw std::runtime_error(directory + ": cannot create the directory: " + ec.message());
  fs::create_directories(dir / "templates", ec);
  if (ec) throw std::runtime_error(directory + "/templates: cannot create: " + ec.message());
  return removed;
}

}  // namespace

void check_output_directory(const std::string& directory) {
  (void)earlier_files(fs::path(directory), directory);
}

WriteSummary write_scenario(Scenario& sc, const std::string& directory,
                            const std::function<void(int, int)>& progress) {
  const fs::path dir(directory);
  WriteSummary sum;
  sum.directory = directory;
  sum.replaced_files = prepare_directory(dir, directory);
  write_pgm_or_throw(dir / "probe_mask.pgm", sc.probe_mask());
  write_calib_yaml((dir / "calib.yaml").string(), sc.intrinsics());
  {
    const config::DrogueModelFile model = drogue_model_file(
        sc.renderer().setup().drogue, std::string("aarvis-sim design ") + sc.design().name);
    io::ErrorText err;
    if (!config::write_drogue_model((dir / "drogue_model.toml").c_str(), model, err)) {
      throw std::runtime_error(err.c_str());
    }
  }

  const std::vector<TemplateCrop> templates = sc.make_templates(10);
  std::ostringstream index;
  index << "file,width,height,range_m,exposure_gain,diameter_px\n";
  for (std::size_t k = 0; k < templates.size(); ++k) {
    char name[32];
    (void)std::snprintf(name, sizeof name, "t%02zu.pgm", k);
    write_pgm_or_throw(dir / "templates" / name, templates[k].view());
    char line[160];
    (void)std::snprintf(line, sizeof line, "%s,%d,%d,%.3f,%.3f,%.2f\n", name, templates[k].width,
                        templates[k].height, templates[k].range_m, templates[k].exposure_gain,
                        templates[k].diameter_px);
    index << line;
  }
  write_text(dir / "templates" / "index.csv", index.str());
  sum.templates = static_cast<int>(templates.size());

  std::ofstream truth(dir / "truth.csv", std::ios::binary);
  if (!truth) throw std::runtime_error((dir / "truth.csv").string() + ": cannot write");
  truth << truth_csv_header() << '\n';
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(sc.width()) *
                                  static_cast<std::size_t>(sc.height()));
  const imaging::ImageU8 view(frame.data(), sc.width(), sc.height());
  const int n = sc.frame_count();
  std::chrono::duration<double> render_time{0.0};
  for (int i = 0; i < n; ++i) {
    TruthRow row;
    const auto t0 = std::chrono::steady_clock::now();
    sc.render(i, view, row);
    render_time += std::chrono::steady_clock::now() - t0;
    write_pgm_or_throw(dir / "frames" / frame_name(i), view);
    write_truth_csv_row(truth, row);
    truth << '\n';
    if (progress) progress(i + 1, n);
  }
  truth.close();
  if (!truth) throw std::runtime_error((dir / "truth.csv").string() + ": write failed");
  sum.frames = n;
  sum.render_seconds = render_time.count();
  if (sc.approach() != nullptr) write_text(dir / "approach.csv", approach_csv(*sc.approach()));

  std::ostringstream txt;
  const pose::CameraIntrinsics& k = sc.intrinsics();
  txt << "aarvis-sim scenario directory\n"
      << "scenario: " << sc.name() << "\n"
      << "description: " << sc.description() << "\n"
      << "seed: " << sc.options().seed << "\n"
      << "rate_hz: " << sc.rate_hz() << "\n"
      << "frames: " << n << "\n"
      << "duration_s: " << n / sc.rate_hz() << "\n"
      << "image: " << k.width << "x" << k.height << " 8-bit grey (P5)\n"
      << "background: " << to_string(sc.background()) << "\n"
      << "sky: " << to_string(sc.sky()) << "\n"
      << "camera_effects: " << (sc.options().camera_effects ? "on" : "off") << "\n"
      << "noise_scale: " << sc.options().noise_scale << "\n"
      << "exposure_scale: " << sc.options().exposure_scale << "\n"
      << "camera: fx " << k.fx << " fy " << k.fy << " cx " << k.cx << " cy " << k.cy << " k1 "
      << k.k1 << " (calib.yaml)\n"
      << "design: " << sc.design().name << " (drogue_model.toml)\n"
      << "drogue: outer diameter " << sc.renderer().setup().drogue.outer_diameter_m
      << " m, dark centre diameter " << sc.renderer().setup().drogue.centre_diameter_m << " m\n"
      << "probe tip: " << sc.renderer().setup().probe.tip_z_m << " m ahead of the camera\n";
  if (sc.approach() != nullptr) {
    txt << "contact_time_s: " << sc.approach()->contact_time_s << " (approach.csv: receiver)\n";
  }
  txt << "files: frames/NNNNNN.pgm truth.csv probe_mask.pgm calib.yaml drogue_model.toml "
         "templates/tNN.pgm templates/index.csv scenario.txt\n"
      << "columns: see docs/simulator.md\n";
  write_text(dir / "scenario.txt", txt.str());
  return sum;
}

}  // namespace aarvis::sim
