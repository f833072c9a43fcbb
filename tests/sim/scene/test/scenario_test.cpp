// Named scenarios and the scenario directory: every name builds, the
// motions do what their names say, templates are right, and the same seed
// writes byte-identical directories.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "aarvis/sim/calib_yaml.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using namespace aarvis::sim;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// Every regular file under a, compared with its counterpart under b.
int compare_trees(const fs::path& a, const fs::path& b) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    CHECK_TEXT(fs::exists(b / rel), rel.c_str());
    CHECK_TEXT(slurp(e.path()) == slurp(b / rel), rel.c_str());
    ++files;
  }
  return files;
}

Options short_options(double duration) {
  Options o;
  o.duration_s = duration;
  return o;
}

}  // namespace

TEST_GROUP(Scenario){};

TEST(Scenario, EveryNamedScenarioBuilds) {
  const auto list = scenario_list();
  CHECK(list.size() >= 16);
  for (const ScenarioInfo& info : list) {
    const auto sc = Scenario::make(info.name, short_options(0.5));
    LONGS_EQUAL(30, sc->frame_count());  // 0.5 s at the default 60 Hz
    CHECK(!sc->description().empty());
  }
}

TEST(Scenario, BadNamesAndOptionsAreRefused) {
  CHECK_THROWS(std::invalid_argument, Scenario::make("x-3000", Options{}));
  Options bad;
  bad.width = 10;
  CHECK_THROWS(std::invalid_argument, Scenario::make("light", bad));
  CHECK_THROWS(std::invalid_argument, parse_background("moon"));
}

TEST(Scenario, StraightMovesHaveTheirSpeed) {
  for (const double v : {0.4, 1.0, 2.0}) {
    const std::string name = "y-" + std::to_string(static_cast<int>(v * 1000));
    const auto sc = Scenario::make(name, Options{});
    // Peak lateral speed between frames (camera x for probe Y).
    double peak = 0.0;
    for (int i = 1; i < sc->frame_count(); ++i) {
      peak = std::max(peak, std::fabs(sc->pose(i).drogue_cam.x() - sc->pose(i - 1).drogue_cam.x()) *
                                sc->rate_hz());
    }
    DOUBLES_EQUAL(v, peak, 0.02 * v);
  }
  // X move: range from 6.5 m to 2 m and back.
  const auto x = Scenario::make("x-1000", Options{});
  double nearest = 1e9;
  for (int i = 0; i < x->frame_count(); ++i) nearest = std::min(nearest, x->pose(i).drogue_cam.z());
  DOUBLES_EQUAL(2.0, nearest, 0.01);
  DOUBLES_EQUAL(6.5, x->pose(0).drogue_cam.z(), 1e-9);
}

TEST(Scenario, WaveReachesItsPitch) {
  for (const int a : {5, 10, 20}) {
    auto sc = Scenario::make("wave-" + std::to_string(a), Options{});
    double peak = 0.0;
    std::vector<std::uint8_t> px(static_cast<std::size_t>(sc->width() * sc->height()));
    for (int i = 0; i < sc->frame_count(); i += 5) {
      TruthRow t;
      sc->render(i, aarvis::imaging::ImageU8(px.data(), sc->width(), sc->height()), t);
      peak = std::max(peak, std::fabs(t.pitch_deg));
    }
    DOUBLES_EQUAL(a, peak, 0.05 * a);
  }
}

TEST(Scenario, SpiralOccludesTheDrogue) {
  auto sc = Scenario::make("spiral", Options{});
  std::vector<std::uint8_t> px(static_cast<std::size_t>(sc->width() * sc->height()));
  double most = 0.0;
  double least = 1.0;
  for (int i = 0; i < sc->frame_count(); i += 3) {
    TruthRow t;
    sc->render(i, aarvis::imaging::ImageU8(px.data(), sc->width(), sc->height()), t);
    most = std::max(most, t.frac_occluded);
    least = std::min(least, t.frac_occluded);
  }
  CHECK(most > 0.3);
  CHECK(least < 0.02);
  // The first pass below the probe (t = 1.5-2.1 s) hides more than the
  // paper's 80 % tracking limit with the centre still in the image.
  double hidden = 0.0;
  for (int i = static_cast<int>(1.5 * sc->rate_hz()); i <= static_cast<int>(2.1 * sc->rate_hz());
       ++i) {
    TruthRow t;
    sc->render(i, aarvis::imaging::ImageU8(px.data(), sc->width(), sc->height()), t);
    const bool centre_in =
        t.u_px >= 0.0 && t.v_px >= 0.0 && t.u_px < sc->width() && t.v_px < sc->height();
    if (centre_in) hidden = std::max(hidden, 1.0 - t.frac_inside * (1.0 - t.frac_occluded));
  }
  CHECK(hidden > 0.85);
  CHECK(hidden < 0.97);
}

TEST(Scenario, TemplatesCoverScalesAndLighting) {
  auto sc = Scenario::make("light", short_options(0.1));
  const auto t = sc->make_templates(10);
  LONGS_EQUAL(10, t.size());
  double gmin = 10.0;
  double gmax = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double expect = sc->intrinsics().fx * 0.61 / t[k].range_m;
    DOUBLES_EQUAL(expect, t[k].diameter_px, 0.02 * expect);
    CHECK(t[k].width >= static_cast<int>(t[k].diameter_px));
    if (k > 0) CHECK(t[k].width > t[k - 1].width);
    gmin = std::min(gmin, t[k].exposure_gain);
    gmax = std::max(gmax, t[k].exposure_gain);
  }
  CHECK(gmax - gmin > 0.3);
}

TEST(Scenario, CalibYamlHasTheOpenCvFields) {
  const std::string y = calib_yaml_text(default_camera());
  CHECK(y.rfind("%YAML:1.0", 0) == 0);
  CHECK(y.find("image_width: 640") != std::string::npos);
  CHECK(y.find("camera_matrix: !!opencv-matrix") != std::string::npos);
  CHECK(y.find("data: [ 1080, 0., 319.5, 0., 1080, 239.5, 0., 0., 1. ]") != std::string::npos);
  CHECK(y.find("data: [ -0.05, 0, 0, 0, 0 ]") != std::string::npos);
}

TEST(Scenario, SameSeedWritesByteIdenticalDirectories) {
  const fs::path root = fs::path(AARVIS_TEST_TMP) / "sim_scenario_test";
  fs::remove_all(root);
  Options o = short_options(0.4);
  o.seed = 42;
  auto a = Scenario::make("moderate", o);
  auto b = Scenario::make("moderate", o);
  o.seed = 43;
  auto c = Scenario::make("moderate", o);
  const WriteSummary sa = write_scenario(*a, (root / "a").string());
  (void)write_scenario(*b, (root / "b").string());
  (void)write_scenario(*c, (root / "c").string());
  LONGS_EQUAL(24, sa.frames);  // 0.4 s at 60 Hz
  const int files = compare_trees(root / "a", root / "b");
  LONGS_EQUAL(24 + 10 + 1 + 1 + 1 + 1 + 1 + 1 + 1,
              files);  // frames, templates, index, mask, calib, drogue model, truth, approach, txt
  CHECK(slurp(root / "a" / "frames" / "000003.pgm") != slurp(root / "c" / "frames" / "000003.pgm"));
  // The truth has a header and one row per frame.
  const std::string truth = slurp(root / "a" / "truth.csv");
  LONGS_EQUAL(25, std::count(truth.begin(), truth.end(), '\n'));
  fs::remove_all(root);
}

TEST(Scenario, ModerateApproachLeavesTheFieldOfViewAndComesBack) {
  const ApproachConfig cfg = ApproachConfig::moderate(1);
  const ApproachRun run = fly_approach(cfg, 30.0);
  const Trajectory tr = approach_trajectory(cfg, run, 30.0);
  const aarvis::pose::CameraModel cam(default_camera());
  const DrogueGeometry g;
  int longest = 0;
  int current = 0;
  int end_of_longest = -1;
  for (std::size_t i = 0; i < tr.samples.size(); ++i) {
    const DrogueProjection p = project_drogue(cam, g, tr.samples[i]);
    if (p.frac_inside == 0.0) {
      if (++current > longest) {
        longest = current;
        end_of_longest = static_cast<int>(i);
      }
    } else {
      current = 0;
    }
  }
  // A spell of a few seconds (2 to 8 s at 30 Hz) fully out of view...
  CHECK(longest >= 60);
  CHECK(longest <= 240);
  // ... after which the drogue is fully back in view.
  bool back = false;
  for (std::size_t i = static_cast<std::size_t>(end_of_longest) + 1; i < tr.samples.size(); ++i) {
    if (project_drogue(cam, g, tr.samples[i]).frac_inside >= 0.999) back = true;
  }
  CHECK(back);
  CHECK(run.contact_time_s > 0.0);
}
