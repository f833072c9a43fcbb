// Drogue designs, sky tones and lens distortion (issue 17 item 3): the
// designs span the variations the issue asks for, each renders the radial
// structure its drogue model states (edges at the model's radii with the
// model's polarity, within 1 px), the scenario draws, templates and writes
// the design, and bad values are refused with a named error.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "aarvis/sim/calib_yaml.hpp"
#include "aarvis/sim/drogue_edges.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"
#include "aarvis/sim/scene_renderer.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using namespace aarvis::sim;
namespace fs = std::filesystem;

namespace {

// The canopy's angle-averaged grey, averaged over its radii.
double canopy_mean(const DrogueGeometry& g) {
  const double r0 = g.collar_outer_radius();
  const double r1 = g.band_inner_radius();
  double s = 0.0;
  for (int i = 0; i < 100; ++i) s += mean_grey(g, r0 + (i + 0.5) / 100.0 * (r1 - r0));
  return s / 100.0;
}

// Angle-averaged profile of a face-on, on-axis render: bins of kBin px of
// the pixel centre's radius.
constexpr double kBin = 0.5;
struct Profile {
  std::vector<double> sum;
  std::vector<double> n;
  double at(double r_px) const {
    const auto i = static_cast<std::size_t>(std::max(0.0, r_px / kBin));
    return n.at(i) > 0 ? sum.at(i) / n.at(i) : std::nan("");  // no pixel centre in the bin
  }
  // The radius (px, bin centres) nearest to r where the profile crosses
  // level, within +-window; -1 if none.
  double crossing(double r, double level, double window) const {
    double best = -1.0;
    for (double x = std::max(kBin, r - window); x + kBin <= r + window; x += kBin) {
      const double a = at(x) - level;
      const double b = at(x + kBin) - level;
      if (std::isnan(a) || std::isnan(b)) continue;
      if ((a <= 0.0) != (b <= 0.0)) {
        const double c = x + 0.5 * kBin + kBin * a / (a - b);
        if (best < 0.0 || std::fabs(c - r) < std::fabs(best - r)) best = c;
      }
    }
    return best;
  }
};

struct FaceOn {
  Profile profile;
  double px_per_m = 0.0;  // image radius per metre on the drogue
  std::vector<std::uint8_t> px;
  int size = 0;
};

// An ideal, distortion-free render of g, face-on, on the optical axis, 400 px
// across, on a flat grey 100, with the probe moved out of the image.
FaceOn render_face_on(const DrogueGeometry& g) {
  RenderSetup s;
  s.camera = default_camera(440, 440);
  s.camera.k1 = 0.0;
  s.drogue = g;
  s.background = BackgroundKind::Flat;
  s.effects.enabled = false;
  s.probe.axis_y_m = 50.0;
  SceneRenderer r(s);
  FaceOn f;
  f.size = 440;
  f.px.resize(440U * 440U);
  const double z = s.camera.fx * g.outer_diameter_m / 400.0;
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.0, 0.0, z);
  TruthRow t;
  r.render(p, nullptr, 0, aarvis::imaging::ImageU8(f.px.data(), 440, 440), t);
  f.px_per_m = s.camera.fx / z;
  const std::size_t bins = static_cast<std::size_t>(220.0 / kBin) + 2;
  f.profile.sum.assign(bins, 0.0);
  f.profile.n.assign(bins, 0.0);
  for (int y = 0; y < 440; ++y) {
    for (int x = 0; x < 440; ++x) {
      const double rr = std::hypot(x - s.camera.cx, y - s.camera.cy);
      if (rr >= 219.0) continue;
      const auto i = static_cast<std::size_t>(rr / kBin);
      f.profile.sum[i] += f.px[static_cast<std::size_t>(y * 440 + x)];
      f.profile.n[i] += 1.0;
    }
  }
  return f;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::string refusal(const Options& o) {
  try {
    (void)Scenario::make("x-400", o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_GROUP(Designs){};

TEST(Designs, TheDesignsSpanTheIssuesVariations) {
  const DrogueDesignTable d = drogue_designs();
  CHECK(d.size() >= 4);
  for (const char* name : {"standard", "banded", "plain", "dark-band"}) {
    STRCMP_EQUAL(name, find_design(name).name);
  }
  int min_ribs = 1000;
  int max_ribs = 0;
  double min_ratio = 1.0;
  double max_ratio = 0.0;
  bool no_band = false, bright_band = false, dark_band = false, dark_marks = false,
       bright_marks = false, metal_ring = false, flat = false, strong = false, light_canopy = false,
       dark_canopy = false;
  for (const DrogueDesign& x : d) {
    const DrogueGeometry& g = x.geometry;
    check_geometry(g);
    CHECK(g.coupling_grey < 40.0F && g.throat_grey < 40.0F);
    min_ribs = std::min(min_ribs, g.panels);
    max_ribs = std::max(max_ribs, g.panels);
    const double ratio = g.centre_diameter_m / g.outer_diameter_m;
    CHECK(ratio >= 0.12 && ratio <= 0.35);
    min_ratio = std::min(min_ratio, ratio);
    max_ratio = std::max(max_ratio, ratio);
    const double canopy = canopy_mean(g);
    no_band |= !g.has_band();
    bright_band |= g.has_band() && g.rim_grey > canopy + 40.0;
    dark_band |= g.has_band() && g.rim_grey < canopy - 40.0;
    dark_marks |= g.rim_marks > 0 && g.rim_mark_grey < g.rim_grey - 100.0F;
    bright_marks |= g.rim_marks > 0 && g.rim_mark_grey > g.rim_grey + 100.0F;
    metal_ring |= g.collar_width_m >= 0.015 && g.collar_grey > 180.0F;
    flat |= g.cone_gain == 0.0F && g.top_light == 0.0F;
    strong |= g.cone_gain >= 0.5F;
    light_canopy |= canopy > 145.0;  // standard's: 117
    dark_canopy |= canopy < 100.0;
  }
  CHECK(min_ribs <= 8);
  CHECK(max_ribs >= 24);
  CHECK(min_ratio <= 0.15);
  CHECK(max_ratio >= 0.33);
  CHECK(no_band && bright_band && dark_band && dark_marks && bright_marks);
  CHECK(metal_ring && flat && strong && light_canopy && dark_canopy);
  // The issue's drogue.
  const DrogueGeometry& b = find_design("banded").geometry;
  DOUBLES_EQUAL(0.66, b.outer_diameter_m, 0.0);
  DOUBLES_EQUAL(0.104, b.centre_diameter_m, 0.0);
  LONGS_EQUAL(18, b.panels);
  LONGS_EQUAL(6, b.rim_marks);
  CHECK(find_design("banded").natural_sky == SkyTone::Bright);
  CHECK(canopy_mean(b) < b.rim_grey - 80.0);
}

TEST(Designs, UnknownDesignsAndBadGeometryAreRefusedByName) {
  try {
    (void)find_design("drouge");
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    STRCMP_EQUAL("unknown design 'drouge' (standard, banded, plain, dark-band)", e.what());
  }
  DrogueGeometry g;
  g.panels = 9;
  CHECK_THROWS(std::invalid_argument, check_geometry(g));
  g = DrogueGeometry{};
  g.coupling_grey = 45.0F;  // not dark enough for dark_threshold 60
  try {
    check_geometry(g);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("coupling_grey = 45", e.what());
  }
  g = DrogueGeometry{};
  g.rim_width_m = 0.0;
  g.rim_marks = 6;  // marks need a band
  CHECK_THROWS(std::invalid_argument, check_geometry(g));
}

TEST(Designs, EachDesignRendersTheEdgesOfItsModel) {
  for (const DrogueDesign& d : drogue_designs()) {
    const DrogueGeometry& g = d.geometry;
    const FaceOn f = render_face_on(g);
    const std::vector<DrogueEdge> edges = drogue_edges(g);
    CHECK_TEXT(!edges.empty(), d.name);
    // The dark centre is dark in the image.
    CHECK_TEXT(f.px[220U * 440U + 220U] < 40, d.name);
    std::vector<double> radii_px;
    for (const DrogueEdge& e : edges) {
      const double r = e.radius_m * f.px_per_m;
      radii_px.push_back(r);
      const double in = mean_grey(g, e.radius_m - 1e-6);
      const double out = mean_grey(g, e.radius_m + 1e-6);
      const double c = f.profile.crossing(r, 0.5 * (in + out), 2.0);
      const std::string what =
          std::string(d.name) + " edge at " + std::to_string(e.radius_m) + " m";
      CHECK_TEXT(c > 0.0, what.c_str());
      CHECK_TEXT(std::fabs(c - r) <= 1.0, what.c_str());
      // Polarity and size of the rendered step.
      const double step = f.profile.at(r + 1.5) - f.profile.at(r - 1.5);
      CHECK_TEXT((step > 0.0) == e.brighter_outward(), what.c_str());
      CHECK_TEXT(std::fabs(step) >= 0.6 * std::fabs(e.step_grey), what.c_str());
    }
    // The outer edge against the flat grey 100.
    const double r_out = g.outer_radius() * f.px_per_m;
    const double c_out =
        f.profile.crossing(r_out, 0.5 * (mean_grey(g, g.outer_radius() - 1e-6) + 100.0), 2.0);
    CHECK_TEXT(std::fabs(c_out - r_out) <= 1.0, d.name);
    // No step of the model's size anywhere else inside the drogue.
    for (double r = 2.0; r < r_out - 2.5; r += kBin) {
      bool near_edge = false;
      for (const double e : radii_px) near_edge |= std::fabs(r - e) < 2.5;
      if (near_edge) continue;
      const double step = std::fabs(f.profile.at(r + 1.5) - f.profile.at(r - 1.5));
      if (step >= kMinEdgeStepGrey) {
        const std::string what =
            std::string(d.name) + ": unlisted step at " + std::to_string(r) + " px";
        FAIL(what.c_str());
      }
    }
  }
}

TEST(Designs, TheDrogueModelFileOfTheIssuesDrogue) {
  // The example of the brief, from the geometry alone.
  const aarvis::config::DrogueModelFile m =
      drogue_model_file(find_design("banded").geometry, "aarvis-sim design banded");
  DOUBLES_EQUAL(0.66, m.outer_diameter_m, 0.0);
  DOUBLES_EQUAL(0.104, m.centre_diameter_m, 0.0);
  LONGS_EQUAL(3, m.edge_count);
  const double banded_r[] = {0.300, 0.090, 0.052};
  const aarvis::config::EdgeStep banded_p[] = {aarvis::config::EdgeStep::BrighterOutward,
                                               aarvis::config::EdgeStep::DarkerOutward,
                                               aarvis::config::EdgeStep::BrighterOutward};
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(banded_r[i], m.edge_radius_m[i], 1e-12);
    CHECK(banded_p[i] == m.edge_polarity[i]);
  }
  STRCMP_EQUAL("aarvis-sim design banded", m.source);
  // Every design's model passes the firmware's checks.
  for (const DrogueDesign& d : drogue_designs()) {
    aarvis::io::ErrorText err;
    CHECK_TEXT(aarvis::config::check_drogue_model(d.name, drogue_model_file(d.geometry, d.name), err),
               err.c_str());
  }
  // standard: band, seam (a dark line: two edges), collar, centre, throat.
  const std::vector<DrogueEdge> e = drogue_edges(find_design("standard").geometry);
  LONGS_EQUAL(6, e.size());
  const double radii[] = {0.277, 0.209, 0.201, 0.118, 0.100, 0.055};
  const bool brighter[] = {true, true, false, false, true, true};
  for (std::size_t i = 0; i < e.size(); ++i) {
    DOUBLES_EQUAL(radii[i], e[i].radius_m, 1e-9);
    CHECK(e[i].brighter_outward() == brighter[i]);
  }
}

TEST(Designs, TheScenarioDrawsTemplatesAndWritesTheDesign) {
  // Templates: at 7 m (t00), 0.07 m from the centre is the banded design's
  // metal ring (bright) and standard's dark coupling.
  for (const char* name : {"standard", "banded"}) {
    Options o;
    o.design = name;
    o.duration_s = 0.05;
    o.width = 320;  // small: a 640x480 renderer takes seconds under ASan
    o.height = 240;
    o.camera_effects = false;
    auto sc = Scenario::make("x-400", o);
    STRCMP_EQUAL(name, sc->design().name);
    const std::vector<TemplateCrop> t = sc->make_templates(10);
    const TemplateCrop& c = t.front();
    const double px_per_m = c.diameter_px / sc->design().geometry.outer_diameter_m;
    const int cx = c.width / 2;
    const int cy = c.height / 2;
    const int dx = static_cast<int>(std::lround(0.07 * px_per_m));
    const int ring = c.view().at(cx + dx, cy);
    CHECK(c.view().at(cx, cy) < 40);
    if (std::string(name) == "banded") {
      CHECK(ring > 180);
      DOUBLES_EQUAL(1080.0 * 0.66 / 7.0, c.diameter_px, 0.5);
    } else {
      CHECK(ring < 40);
    }
  }
  // The directory: drogue_model.toml and the design in scenario.txt.
  const fs::path dir = fs::path(AARVIS_TEST_TMP) / "design_writer";
  fs::remove_all(dir);
  Options o;
  o.width = 160;
  o.height = 120;
  o.duration_s = 0.05;
  o.design = "banded";
  auto sc = Scenario::make("x-400", o);
  (void)write_scenario(*sc, dir.string());
  // The firmware's reader reads the design's edges back.
  static aarvis::config::ConfigText text;  // 64 KiB: not on the stack
  aarvis::config::DrogueModelFile back;
  aarvis::io::ErrorText err;
  CHECK_TEXT(aarvis::config::load_drogue_model((dir / "drogue_model.toml").c_str(), text, back, err),
             err.c_str());
  const std::vector<DrogueEdge> edges = drogue_edges(find_design("banded").geometry);
  LONGS_EQUAL(edges.size(), back.edge_count);
  for (int i = 0; i < back.edge_count; ++i) {
    DOUBLES_EQUAL(edges[static_cast<std::size_t>(i)].radius_m, back.edge_radius_m[i], 1e-4);
  }
  DOUBLES_EQUAL(0.66, back.outer_diameter_m, 1e-9);
  STRCMP_EQUAL("aarvis-sim design banded", back.source);
  STRCMP_CONTAINS(
      "edge_radius_m = [0.3000, 0.0900, 0.0520]\n"
      "edge_polarity = [\"brighter-outward\", \"darker-outward\", \"brighter-outward\"]\n",
      slurp(dir / "drogue_model.toml").c_str());
  const std::string txt = slurp(dir / "scenario.txt");
  STRCMP_CONTAINS("\ndesign: banded (drogue_model.toml)\n", txt.c_str());
  STRCMP_CONTAINS("\nsky: bright\n", txt.c_str());
  STRCMP_CONTAINS("drogue: outer diameter 0.66 m, dark centre diameter 0.104 m", txt.c_str());
  fs::remove_all(dir);
}

TEST(Designs, SkiesBrighterAndDarkerThanTheCanopyOnEveryBackground) {
  const auto mean = [](const Background& b) {
    const auto p = b.panorama();
    double s = 0.0;
    for (int y = 0; y < p.height(); ++y) {
      for (int x = 0; x < p.width(); ++x) s += p.at(x, y);
    }
    return s / (static_cast<double>(p.width()) * p.height());
  };
  for (const BackgroundKind k : {BackgroundKind::Sky, BackgroundKind::Tanker,
                                 BackgroundKind::Hangar, BackgroundKind::Flat}) {
    const double normal = mean(Background(k, 160, 120, 3));
    const double bright = mean(Background(k, 160, 120, 3, SkyTone::Bright));
    const double dark = mean(Background(k, 160, 120, 3, SkyTone::Dark));
    CHECK_TEXT(dark < normal - 30.0 && bright > normal + 30.0, to_string(k));
  }
  const double bright_sky = mean(Background(BackgroundKind::Sky, 160, 120, 3, SkyTone::Bright));
  const double dark_sky = mean(Background(BackgroundKind::Sky, 160, 120, 3, SkyTone::Dark));
  for (const DrogueDesign& d : drogue_designs()) {
    const double canopy = canopy_mean(d.geometry);
    CHECK_TEXT(bright_sky > canopy, d.name);
    if (std::string(d.name) != "banded") CHECK_TEXT(dark_sky < canopy, d.name);  // dark canopy
  }
  // The design's natural sky unless the option says otherwise.
  Options o;
  o.duration_s = 0.05;
  o.width = 160;
  o.height = 120;
  o.design = "banded";
  CHECK(Scenario::make("x-400", o)->sky() == SkyTone::Bright);
  o.sky = SkyTone::Dark;
  CHECK(Scenario::make("x-400", o)->sky() == SkyTone::Dark);
  o.design = "standard";
  o.sky.reset();
  CHECK(Scenario::make("x-400", o)->sky() == SkyTone::Normal);
  CHECK_THROWS(std::invalid_argument, parse_sky("grey"));
}

TEST(Designs, LensDistortionReachesTheRendererAndTheCalibration) {
  Options o;
  o.duration_s = 0.05;
  o.width = 160;
  o.height = 120;
  o.k1 = -0.3;
  auto sc = Scenario::make("x-400", o);
  DOUBLES_EQUAL(-0.3, sc->intrinsics().k1, 0.0);
  STRCMP_CONTAINS("data: [ -0.3, 0, 0, 0, 0 ]", calib_yaml_text(sc->intrinsics()).c_str());
  // The renderer: the dark centre of an off-axis drogue where the k1 = -0.3
  // lens puts it, 2 px from where the default lens would (pixels darker
  // than 60 inside the collar: the struts are dark too). 320x240 with the
  // field of view of the 640x480 camera (a 640x480 renderer takes seconds
  // under ASan).
  RenderSetup s;
  s.camera = default_camera(320, 240);
  s.camera.fx = s.camera.fy = 540.0;
  s.camera.k1 = -0.3;
  s.background = BackgroundKind::Flat;
  s.effects.enabled = false;
  SceneRenderer r(s);
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.6, -0.45, 3.0);
  std::vector<std::uint8_t> px(320U * 240U);
  TruthRow t;
  r.render(p, nullptr, 0, aarvis::imaging::ImageU8(px.data(), 320, 240), t);
  double sx = 0.0, sy = 0.0, n = 0.0;
  const double collar_px = 540.0 * (s.drogue.centre_radius() + 0.5 * s.drogue.collar_width_m) / 3.0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      if (std::hypot(x - t.u_px, y - t.v_px) > collar_px) continue;
      if (px[static_cast<std::size_t>(y * 320 + x)] < 60 && r.probe_mask().at(x, y) == 0) {
        sx += x;
        sy += y;
        n += 1.0;
      }
    }
  }
  CHECK(n > 50.0);
  // Expected: the area centroid of the dark centre's image (its boundary
  // projected through the lens; under this distortion it lies 0.8 px from
  // the projected centre point).
  const auto image_centroid = [&](const aarvis::pose::CameraModel& cam) {
    std::vector<Eigen::Vector2d> q;
    for (int k = 0; k < 720; ++k) {
      const double a = 2.0 * M_PI * k / 720.0;
      q.push_back(cam.project(p.drogue_cam + s.drogue.centre_radius() *
                                                 Eigen::Vector3d(std::cos(a), std::sin(a), 0.0)));
    }
    double area = 0.0;
    Eigen::Vector2d m(0.0, 0.0);
    for (std::size_t i = 0, j = q.size() - 1; i < q.size(); j = i++) {
      const double cross = q[j].x() * q[i].y() - q[i].x() * q[j].y();
      area += cross;
      m += cross * (q[j] + q[i]);
    }
    return Eigen::Vector2d(m / (3.0 * area));
  };
  const Eigen::Vector2d c = image_centroid(r.camera());
  DOUBLES_EQUAL(c.x(), sx / n, 0.3);
  DOUBLES_EQUAL(c.y(), sy / n, 0.3);
  RenderSetup d = s;
  d.camera.k1 = -0.05;
  const Eigen::Vector2d c_default = image_centroid(aarvis::pose::CameraModel(d.camera));
  CHECK((c - c_default).norm() > 1.5);
}

TEST(Designs, BadDesignSkyAndLensOptionsAreRefused) {
  Options o;
  o.design = "drouge";
  STRCMP_EQUAL("unknown design 'drouge' (standard, banded, plain, dark-band)", refusal(o).c_str());
  for (const double k1 : {-0.41, 0.11, std::nan("")}) {
    o = Options{};
    o.k1 = k1;
    STRCMP_CONTAINS("is out of range [-0.4, 0.1]", refusal(o).c_str());
  }
  // In range, but the lens folds inside a 1280x1024 image: the firmware's
  // calibration check would refuse its calib.yaml, so it is not rendered.
  o = Options{};
  o.k1 = -0.4;
  o.width = 1280;
  o.height = 1024;
  STRCMP_CONTAINS("camera (k1 = -0.4, 1280x1024): distortion_coefficients: radial distortion folds",
                  refusal(o).c_str());
  // Frames too small for a plausible field of view (fast tests) still build,
  // with any k1 in range.
  o.width = 64;
  o.height = 48;
  o.duration_s = 0.05;
  STRCMP_EQUAL("", refusal(o).c_str());
}
