// The `standard` design renders the bytes it rendered before the drogue
// designs existed (issue 17 item 3): the evaluation figures in
// docs/results.md were measured on these frames and must not move.
//
// The expected FNV-1a hashes were printed by this same test built on main
// at 6ec2de7 (before DrogueGeometry had designs), then pasted here. The
// frames cover every layer of the drogue (throat, coupling, collar, panels,
// struts, seam, rim), face-on and inclined, with and without the camera
// effects, on three backgrounds, and the template bank. The bank's hash
// changed once on purpose: its crops became tight (the drogue's bounding
// square, docs/templates.md) instead of 2 px loose each side, printed by
// this test at that change.
#include <cstdint>
#include <cstdio>
#include <vector>

#include <Eigen/Geometry>

#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scene_renderer.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using namespace aarvis::sim;

namespace {

std::uint64_t fnv1a(const std::vector<std::uint8_t>& px, std::uint64_t h = 1469598103934665603ULL) {
  for (const std::uint8_t b : px) {
    h ^= b;
    h *= 1099511628211ULL;
  }
  return h;
}

// One frame of a renderer built from setup at pose p.
std::uint64_t render_hash(const RenderSetup& setup, const RelativePose& p, const RelativePose* prev,
                          int frame) {
  SceneRenderer r(setup);
  std::vector<std::uint8_t> px(static_cast<std::size_t>(r.width() * r.height()));
  TruthRow t;
  r.render(p, prev, frame, aarvis::imaging::ImageU8(px.data(), r.width(), r.height()), t);
  return fnv1a(px);
}

void check_hash(const char* what, std::uint64_t expect, std::uint64_t got) {
  if (expect != got) {
    (void)std::printf("\n%s: expected 0x%016llxULL, rendered 0x%016llxULL\n", what,
                      static_cast<unsigned long long>(expect),
                      static_cast<unsigned long long>(got));
  }
  CHECK_TEXT(expect == got, what);
}

}  // namespace

TEST_GROUP(StandardFrames){};

TEST(StandardFrames, IdealFaceOnAndInclinedAreUnchanged) {
  RenderSetup s;
  s.camera = default_camera(320, 240);
  s.background = BackgroundKind::Sky;
  s.effects.enabled = false;
  RelativePose p;
  p.drogue_cam = Eigen::Vector3d(0.05, -0.10, 2.2);  // 300 px across: every layer resolved
  check_hash("face-on 2.2 m", 0x5d2035ead077ba62ULL, render_hash(s, p, nullptr, 0));
  p.drogue_cam = Eigen::Vector3d(-0.30, -0.20, 3.0);
  p.R_cam_drogue = (Eigen::AngleAxisd(0.30, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(-0.20, Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
  check_hash("inclined 3 m", 0x0757eaf8f3a25eb3ULL, render_hash(s, p, nullptr, 0));
}

TEST(StandardFrames, FramesWithCameraEffectsAreUnchanged) {
  RenderSetup s;
  s.camera = default_camera(320, 240);
  s.background = BackgroundKind::Tanker;
  s.seed = 7;
  RelativePose p0;
  p0.drogue_cam = Eigen::Vector3d(0.0, -0.15, 4.0);
  RelativePose p1 = p0;
  p1.t_s = 1.0 / 60.0;
  p1.drogue_cam.x() += 0.05;  // motion blur
  check_hash("tanker, effects, blur", 0xa9c7ab34f12d8daaULL, render_hash(s, p1, &p0, 3));
}

TEST(StandardFrames, ScenarioFramesAndTemplatesAreUnchanged) {
  Options o;
  o.width = 320;
  o.height = 240;
  o.duration_s = 2.0;
  auto sc = Scenario::make("x-400", o);
  std::vector<std::uint8_t> px(320U * 240U);
  TruthRow t;
  std::uint64_t h = 1469598103934665603ULL;
  for (const int i : {0, 60, 119}) {
    sc->render(i, aarvis::imaging::ImageU8(px.data(), 320, 240), t);
    h = fnv1a(px, h);
  }
  check_hash("x-400 frames 0, 60, 119", 0xda6d66cef9a9cae7ULL, h);
  std::uint64_t ht = 1469598103934665603ULL;
  for (const TemplateCrop& c : sc->make_templates(10)) ht = fnv1a(c.pixels, ht);
  check_hash("x-400 template bank", 0x2ac6782484592fb2ULL, ht);
}
