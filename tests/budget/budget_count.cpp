// budget_count: the inputs of docs/results/target-budget.md, run through the
// flight code with the target board's configuration (bsp/arm64-mc/config.toml)
// and cut into segments by calls of aarvis_budget_mark(). It counts nothing
// itself: a counter outside the program (callgrind on the host, the qemu
// plugin insn_count_plugin.c on aarch64) snapshots its instruction count at
// every mark, and budget_table.py pairs those snapshots with the labels this
// program prints at the end. Same source, same inputs on both machines.
//
// Usage: budget_count CONFIG_TOML [--quick]   (--quick: the self-test's case only)
//        budget_count --selftest              (a loop of a known length)
// Host tool (test support): std library and printf are fine; the flight
// code it runs is unchanged.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "aarvis/config/config.hpp"
#include "aarvis/config/mapping.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/topology/topology.hpp"
#include "aarvis/tracker/tracker.hpp"
#include "synth.hpp"

namespace synth = aarvis::detector::synth;
using aarvis::imaging::FixedImage;

// The counter's hook: an empty function that is never inlined, cloned or
// analysed away, whose address the counters know (callgrind: by name; the
// qemu plugin: by the address nm gives).
extern "C" __attribute__((noinline, noipa, used)) void aarvis_budget_mark() {
  asm volatile("" ::: "memory");
}

namespace {

// Segment k is what runs after the k-th mark up to the next one. A mark is
// made first and labelled after, so the labelling's few stores fall into the
// new segment, never into the stage that just ended.
struct Label {
  const char* group;
  const char* stage;
  int param;  // drogue diameter, input number, ...
  int frame;
  int extra;  // iterations per level, points of the ellipse, ... (-1: none)
};
constexpr int kMaxLabels = 2048;
Label g_labels[kMaxLabels];
int g_marks = 0;

void mark(const char* group, const char* stage, int param = 0, int frame = 0) {
  aarvis_budget_mark();
  if (g_marks < kMaxLabels) g_labels[g_marks] = Label{group, stage, param, frame, -1};
  ++g_marks;
}
void set_extra(int value) {
  if (g_marks > 0 && g_marks <= kMaxLabels) g_labels[g_marks - 1].extra = value;
}
void idle() { mark("-", "-"); }

constexpr int kW = 640;
constexpr int kH = 480;
// The pose's drogue (bsp/arm64-mc/config.toml [pose]): 0.61 m canopy, 0.20 m centre.
constexpr float kRatio = 0.61F / 0.20F;

FixedImage<std::uint8_t, kW, kH> g_frame;
FixedImage<std::uint8_t, kW, kH> g_mask;
FixedImage<std::uint8_t, kW, kH> g_scratch;
FixedImage<std::uint8_t, 512, 512> g_template;

// --- the board's parts: a virtual clock, a camera that hands out g_frame,
// a CAN bus that takes every frame, a health output that does nothing.
class Clock final : public aarvis::hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override { return now_; }
  void sleep_until(std::int64_t t) noexcept override {
    if (t > now_) now_ = t;
  }
  std::int64_t now_ = 1'000'000'000;
};
class Camera final : public aarvis::hal::Camera {
 public:
  explicit Camera(Clock& clock) noexcept : clock_(clock) {}
  aarvis::hal::CameraStatus start() noexcept override { return aarvis::hal::CameraStatus::Ok; }
  void stop() noexcept override {}
  aarvis::hal::CameraStatus acquire_latest(aarvis::hal::Frame& out, std::int64_t) noexcept override {
    out = aarvis::hal::Frame{};
    out.luma = g_frame.view().data();
    out.width = g_frame.width();
    out.height = g_frame.height();
    out.stride_bytes = g_frame.view().stride_bytes();
    out.exposure_ns = clock_.now_ns() - 4'000'000;
    out.sequence = ++sequence_;
    out.buffer_index = 0;
    return aarvis::hal::CameraStatus::Ok;
  }
  void release(const aarvis::hal::Frame&) noexcept override {}
  aarvis::hal::CameraCounters counters() const noexcept override { return {}; }

 private:
  Clock& clock_;
  std::uint32_t sequence_ = 0;
};
class Bus final : public aarvis::hal::CanBus {
 public:
  aarvis::hal::CanTxResult send(const aarvis::hal::CanFrame&) noexcept override {
    ++status_.tx_frames;
    return aarvis::hal::CanTxResult::Sent;
  }
  bool receive(aarvis::hal::CanFrame&) noexcept override { return false; }
  aarvis::hal::CanStatus status() const noexcept override { return status_; }

 private:
  aarvis::hal::CanStatus status_{};
};
class Health final : public aarvis::hal::Health {
 public:
  void kick_watchdog() noexcept override {}
  void set_healthy(bool) noexcept override {}
};

// The pipeline's two stages, each in its own segment (the executive's
// acquire before and filter + publish after fall into the segments the
// caller opens).
class MarkedWork final : public aarvis::executive::CycleWork {
 public:
  explicit MarkedWork(aarvis::pipeline::DroguePipeline& p) noexcept : p_(p) {}
  void detect_or_track(const aarvis::executive::CycleInput& in) noexcept override {
    mark(group_, p_.state() == aarvis::executive::VisionState::Tracking ? "track" : "detect",
         param_, frame_);
    const int label = g_marks - 1;
    p_.detect_or_track(in);
    const auto& r = p_.report();
    if (r.refreshed && label < kMaxLabels) g_labels[label].stage = "track_refresh";
    if (r.stage == aarvis::pipeline::Stage::Track && r.found) {
      // iterations of the levels, as one number: 30/30/30 -> 303030
      int code = 0;
      for (int j = r.track.levels_used - 1; j >= 0; --j) code = code * 100 + r.track.iterations[j];
      set_extra(code);
    }
  }
  void estimate_pose(aarvis::executive::Measurement& out) noexcept override {
    mark(group_, "pose", param_, frame_);
    p_.estimate_pose(out);
    set_extra(p_.report().pose_source == aarvis::pipeline::PoseSource::Ellipse
                  ? p_.report().ellipse_points
                  : -1);
    mark(group_, "filter_publish", param_, frame_);
  }
  void reset() noexcept override { p_.reset(); }
  const char* group_ = "";
  int param_ = 0;
  int frame_ = 0;

 private:
  aarvis::pipeline::DroguePipeline& p_;
};

aarvis::config::ConfigText g_text;
aarvis::config::Config g_config;
aarvis::topology::Topology g_topo;
Clock g_clock;
Camera g_camera{g_clock};
Bus g_bus;
Health g_health;
MarkedWork g_work{g_topo.pipeline()};
aarvis::tracker::Tracker g_tracker{aarvis::tracker::TrackerConfig{}};
// A second detector with the same configuration and bank, only to print the
// template matching's work bound (the pipeline's own detector is private).
aarvis::detector::Detector g_bound_detector{aarvis::detector::DetectorConfig{}};

// The bank: 10 templates (detector.max_templates), 60..440 px, spaced
// geometrically, drawn like the frames' drogue.
constexpr int kBank = 10;
float bank_diameter(int i) {
  return 60.0F * std::pow(440.0F / 60.0F, static_cast<float>(i) / (kBank - 1));
}
aarvis::imaging::ConstImageU8 render_template(float d, float rotation) {
  const int side = static_cast<int>(std::lround(d / 2.0F)) * 2;
  (void)g_template.resize(side, side);
  synth::fill(g_template.view(), 185);
  synth::Drogue dr;
  dr.diameter = d;
  dr.ratio = kRatio;
  dr.cx = 0.5F * static_cast<float>(side - 1);
  dr.cy = dr.cx;
  dr.rotation = rotation;
  synth::draw_drogue(g_template.view(), dr);
  return g_template.view();
}

// A drogue of diameter d at (cx, cy) over a sky gradient with noise, and the
// probe: a short stub at the bottom edge (its mask is in use, nothing hidden).
void drogue_frame(float d, float cx, float cy, std::uint32_t seed) {
  synth::sky(g_frame.view(), 165, 205);
  synth::Drogue dr;
  dr.cx = cx;
  dr.cy = cy;
  dr.diameter = d;
  dr.ratio = kRatio;
  synth::draw_drogue(g_frame.view(), dr);
  synth::noise(g_frame.view(), 3.0F, seed);
  synth::fill(g_scratch.view(), 0);
  synth::probe(g_frame.view(), g_scratch.view(), 320.0F, 474.0F, 3.0F, 4.0F, 90);
}

// Detection inputs: drogues, and frames built to make every path work
// (template matching on every template always runs in full; the dark-centre
// verification of max_verify candidates; the whole-image fallback with the
// region table as full as it gets).
struct DetectInput {
  const char* name;
  void (*make)();
};
void clutter_frame(int count, std::uint32_t seed) {
  synth::sky(g_frame.view(), 160, 200);
  synth::clutter(g_frame.view(), seed, count);
}
void disc_grid(int pitch, float r) {
  synth::fill(g_frame.view(), 200);
  for (int y = pitch / 2; y < kH; y += pitch) {
    for (int x = pitch / 2; x < kW; x += pitch) {
      synth::draw_disc(g_frame.view(), static_cast<float>(x), static_cast<float>(y), r, 10);
    }
  }
}
void ring_grid(int pitch, float r) {
  synth::fill(g_frame.view(), 200);
  for (int y = pitch / 2; y < kH; y += pitch) {
    for (int x = pitch / 2; x < kW; x += pitch) {
      synth::draw_disc(g_frame.view(), static_cast<float>(x), static_cast<float>(y), r, 10);
      synth::draw_disc(g_frame.view(), static_cast<float>(x), static_cast<float>(y), r * 0.5F, 200);
    }
  }
}
void checkerboard(int cell) {
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      g_frame.view().at(x, y) = static_cast<std::uint8_t>(((x / cell + y / cell) % 2) != 0 ? 20 : 200);
    }
  }
}
const DetectInput kDetectInputs[] = {
    {"drogue 100 px", [] { drogue_frame(100.0F, 300.0F, 220.0F, 7); }},
    {"drogue 300 px", [] { drogue_frame(300.0F, 320.0F, 240.0F, 7); }},
    {"clutter 60, no drogue", [] { clutter_frame(60, 5); }},
    {"clutter 200, no drogue", [] { clutter_frame(200, 11); }},
    {"uniform noise", [] { synth::random_pixels(g_frame.view(), 3); }},
    {"dark discs, 32 px grid", [] { disc_grid(32, 12.0F); }},
    {"dark discs, 12 px grid", [] { disc_grid(12, 4.0F); }},
    {"dark rings, 40 px grid", [] { ring_grid(40, 18.0F); }},
    {"dark rings, 140 px grid", [] { ring_grid(140, 60.0F); }},
    {"checkerboard 3 px", [] { checkerboard(3); }},
    {"checkerboard 8 px", [] { checkerboard(8); }},
};

bool setup(const char* config_path, bool ellipse, bool force_iterations) {
  aarvis::io::ErrorText error;
  if (!aarvis::config::load(config_path, nullptr, g_text, g_config, error)) {
    std::fprintf(stderr, "budget_count: %s\n", error.c_str());
    return false;
  }
  aarvis::pipeline::PipelineConfig pc = aarvis::config::to_pipeline_config(g_config);
  if (ellipse) pc.estimator = aarvis::pose::Estimator::Ellipse;
  if (force_iterations) {
    // Every level runs its cap (max_iterations; finest_max_iterations at
    // level 0): the early exits (||dp|| <= eps, the MAE stalled for
    // `patience`) can only shorten a step, so this is the step's bound by
    // construction.
    pc.tracker.eps = 0.0F;
    pc.tracker.mae_patience = pc.tracker.max_iterations + 1;
  }
  synth::fill(g_mask.view(), 0);
  synth::fill(g_scratch.view(), 0);
  synth::probe(g_scratch.view(), g_mask.view(), 320.0F, 474.0F, 3.0F, 4.0F, 90);
  if (!g_topo.pipeline().configure(pc, aarvis::pose::CameraModel(aarvis::pose::default_sim_intrinsics()),
                                   g_mask.view())) {
    std::fprintf(stderr, "budget_count: the pipeline refused the configuration of %s\n", config_path);
    return false;
  }
  g_bound_detector.configure(pc.detector);
  for (int i = 0; i < kBank; ++i) {
    const aarvis::imaging::ConstImageU8 t =
        render_template(bank_diameter(i), 0.2F * static_cast<float>(i));
    if (!g_topo.pipeline().add_template(t) || !g_bound_detector.add_template(t)) {
      std::fprintf(stderr, "budget_count: template %d (%.0f px) refused\n", i, bank_diameter(i));
      return false;
    }
  }
  return true;
}

void step(const char* group, int param, int frame) {
  g_work.group_ = group;
  g_work.param_ = param;
  g_work.frame_ = frame;
  mark(group, "acquire", param, frame);
  (void)g_topo.executive().step();
  idle();
}

// Detection on every input, from a reset pipeline.
void detect_cases() {
  int i = 0;
  for (const DetectInput& in : kDetectInputs) {
    in.make();
    g_topo.pipeline().reset();
    step("detect", i, 0);
    std::printf("# detect input %d: %s: %s\n", i, in.name,
                g_topo.pipeline().report().found ? "found" : "not found");
    ++i;
  }
}

// Detection of a drogue of diameter d, then `frames` tracked frames with the
// drogue moving 0.7 px right and 0.4 px up per frame.
void track_case(const char* group, float d, int frames) {
  g_topo.pipeline().reset();
  for (int f = 0; f <= frames; ++f) {
    drogue_frame(d, 320.0F + 0.7F * static_cast<float>(f), 240.0F - 0.4F * static_cast<float>(f),
                 100U + static_cast<std::uint32_t>(f));
    step(group, static_cast<int>(d), f);
  }
  const auto& r = g_topo.pipeline().report();
  std::printf("# %s %.0f px: last frame %s, base level %d, levels %d, iterations", group, d,
              r.found ? "tracked" : "LOST", r.track.base_log2, r.track.levels_used);
  for (int j = r.track.levels_used - 1; j >= 0; --j) std::printf(" %d", r.track.iterations[j]);
  std::printf(", pose %s, %d contour points\n",
              r.pose_source == aarvis::pipeline::PoseSource::Ellipse ? "ellipse" : "homography",
              r.ellipse_points);
}

// A drogue growing 2 % per frame from d: the template refresh (at 1.4x the
// template's scale) runs on a tracked frame.
void grow_case(const char* group, float d, int frames) {
  g_topo.pipeline().reset();
  for (int f = 0; f <= frames; ++f) {
    drogue_frame(d * std::pow(1.02F, static_cast<float>(f)), 320.0F, 240.0F,
                 200U + static_cast<std::uint32_t>(f));
    step(group, static_cast<int>(d), f);
  }
  const auto& r = g_topo.pipeline().report();
  std::printf("# %s from %.0f px, +2 %%/frame, %d frames: %s, %u refreshes, %u losses,"
              " scale %.3f\n", group, d, frames, r.found ? "tracked" : "LOST",
              static_cast<unsigned>(r.refreshes), static_cast<unsigned>(r.losses), 1.0F + r.track.p[0]);
}

// The tracker alone (the pipeline's tracker configuration, forced to every
// iteration), levels 1..3 and 1 or max_iterations iterations per level:
// differences give the cost of one iteration at each level.
void tracker_cases(float d) {
  const aarvis::tracker::TrackerConfig base = aarvis::config::to_tracker_config(g_config);
  const int iters[2] = {1, base.max_iterations};
  for (int levels = 1; levels <= base.levels; ++levels) {
    for (const int it : iters) {
      aarvis::tracker::TrackerConfig c = base;
      c.levels = levels;
      c.max_iterations = it;
      c.finest_max_iterations = 0;  // every level the same count: the per-iteration cost
      c.eps = 0.0F;
      c.mae_patience = it + 1;
      (void)g_tracker.configure(c);
      (void)g_tracker.set_probe_mask(g_mask.view());
      drogue_frame(d, 320.0F, 240.0F, 100U);
      const aarvis::tracker::RoiF roi{320.0F + 0.5F - d / 2, 240.0F + 0.5F - d / 2, d, d};
      mark("tracker", "init", static_cast<int>(d), levels * 1000 + it);
      const aarvis::tracker::InitStatus s = g_tracker.init(g_frame.view(), roi);
      idle();
      drogue_frame(d, 320.7F, 239.6F, 101U);
      mark("tracker", "step", static_cast<int>(d), levels * 1000 + it);
      const aarvis::tracker::TrackResult r = g_tracker.step(g_frame.view());
      idle();
      std::printf("# tracker %.0f px levels %d max_iterations %d: init %d, %s, base level %d,"
                  " template px %d/%d/%d, iterations",
                  d, levels, it, static_cast<int>(s), r.lost ? "LOST" : "tracked", r.base_log2,
                  g_tracker.template_pixels(0), g_tracker.template_pixels(1),
                  g_tracker.template_pixels(2));
      for (int j = r.levels_used - 1; j >= 0; --j) std::printf(" %d", r.iterations[j]);
      std::printf("\n");
    }
  }
}

// The self-test: a loop of 2 instructions per pass, 1e6 passes, between two
// marks (budget_plugin_selftest checks the counter's figure).
int selftest() {
  mark("selftest", "loop", 1000000, 0);
  long n = 1000000;
#if defined(__aarch64__)
  asm volatile("1: subs %0, %0, #1\n\tb.ne 1b" : "+r"(n) : : "cc");
#elif defined(__x86_64__)
  asm volatile("1: sub $1, %0\n\tjne 1b" : "+r"(n) : : "cc");
#else
#error "budget_count --selftest: aarch64 or x86-64 only"
#endif
  idle();
  return 0;
}

void print_labels() {
  // One line per mark, in order: "mark K GROUP|STAGE|PARAM|FRAME|EXTRA".
  for (int k = 0; k < g_marks && k < kMaxLabels; ++k) {
    const Label& l = g_labels[k];
    std::printf("mark %d %s|%s|%d|%d|%d\n", k + 1, l.group, l.stage, l.param, l.frame, l.extra);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--selftest") == 0) {
    const int rc = selftest();
    print_labels();
    return rc;
  }
  if (argc < 2 || argc > 3 || (argc == 3 && std::strcmp(argv[2], "--quick") != 0)) {
    std::fprintf(stderr, "usage: budget_count CONFIG_TOML [--quick] | budget_count --selftest\n");
    return 2;
  }
  const bool quick = argc == 3;
  (void)g_frame.resize(kW, kH);
  (void)g_mask.resize(kW, kH);
  (void)g_scratch.resize(kW, kH);

  // The board's configuration as it is: detection on every input, tracking
  // as configured (early exits on), the homography pose.
  if (!setup(argv[1], false, false)) return 1;
  g_topo.connect(g_config, aarvis::hal::Board{g_clock, g_camera, g_bus, g_health}, g_work);
  g_topo.executive().start();
  std::printf("# config %s: tracker levels %d, max_iterations %d; detector templates %d"
              " (60..440 px), NCC multiply-add bound %lld per frame\n",
              argv[1], g_config.tracker.pyramid_levels, g_config.tracker.max_iterations,
              g_topo.pipeline().template_count(),
              static_cast<long long>(g_bound_detector.worst_case_macs(kW, kH)));
  detect_cases();
  track_case("track-asis", 160.0F, 3);
  if (!quick) {
    track_case("track-asis", 100.0F, 3);
    track_case("track-asis", 300.0F, 3);
  }
  if (!quick) {
    // Forced to max_iterations on every level: the tracking bound.
    if (!setup(argv[1], false, true)) return 1;
    const float sides[] = {100.0F, 160.0F, 240.0F, 320.0F, 440.0F};
    for (const float d : sides) track_case("track-max", d, 2);
    grow_case("grow-max", 150.0F, 20);
    // The ellipse pose, on drogues whose dark centre's contour is long.
    if (!setup(argv[1], true, true)) return 1;
    const float big[] = {240.0F, 440.0F};
    for (const float d : big) track_case("ellipse-max", d, 2);
    // The template at the cap (160 px at full resolution, 320 px from the
    // half-resolution level) and half the cap (what a cap of 80 would cost).
    tracker_cases(80.0F);
    tracker_cases(160.0F);
    tracker_cases(320.0F);
  }
  print_labels();
  return 0;
}
