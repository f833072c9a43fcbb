// bench_detector: detection time at 640x480 with K = 10 templates (30..400 px
// drogues), over drogue scenes and adversarial frames. Not a test: prints
// figures for docs/results/detector.md.
// Usage: bench_detector [repetitions [INPUT]]   (INPUT: only the inputs whose
// name contains it, e.g. "noise" for a profile of one frame)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include "aarvis/detector/detector.hpp"
#include "bank.hpp"
#include "bench_inputs.hpp"
#include "synth.hpp"

namespace synth = aarvis::detector::synth;
using aarvis::detector::Detection;
using aarvis::detector::Detector;
using aarvis::detector::DetectorConfig;
namespace bench = aarvis::detector::bench;

namespace {
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

aarvis::imaging::FixedImage<std::uint8_t, 640, 480> g_frame;
Detector g_det{DetectorConfig{}};

}  // namespace

int main(int argc, char** argv) {
  int reps = argc > 1 ? static_cast<int>(std::strtol(argv[1], nullptr, 10)) : 30;
  if (reps < 1) reps = 1;
  const char* only = argc > 2 ? argv[2] : nullptr;
  const int k = synth::add_bank(g_det, 10, 30.0F, 400.0F);
  (void)g_frame.resize(640, 480);
  std::printf("bench_detector: 640x480, K = %d templates (30..400 px), %d repetitions per input\n",
              k, reps);
  std::printf("NCC multiply-add bound per frame: %lld\n",
              static_cast<long long>(g_det.worst_case_macs(640, 480)));
  for (int i = 0; i < k; ++i) {
    std::printf("  template %d: %3.0f px, coarse level %d, final level %d\n", i,
                synth::bank_diameter(i, 10, 30.0F, 400.0F), g_det.coarse_level(i),
                g_det.final_level(i));
  }
  std::printf("%-24s %9s %9s %9s %9s %12s %10s %10s %-15s\n", "input", "wall med", "wall max",
              "cpu med", "cpu max", "NCC MACs", "seg px", "shape px", "result");
  std::vector<double> all;
  std::vector<double> all_cpu;
  for (const bench::Input& in : bench::kInputs) {
    if (only != nullptr && std::strstr(in.name, only) == nullptr) continue;
    in.make(g_frame.view());
    std::vector<double> t;
    std::vector<double> c;
    Detection d = g_det.detect(g_frame.view());  // warm-up (first touch of the buffers)
    for (int r = 0; r < reps; ++r) {
      const double c0 = thread_cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      d = g_det.detect(g_frame.view());
      const auto t1 = std::chrono::steady_clock::now();
      c.push_back(thread_cpu_ms() - c0);
      t.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    all.insert(all.end(), t.begin(), t.end());
    all_cpu.insert(all_cpu.end(), c.begin(), c.end());
    std::sort(t.begin(), t.end());
    std::sort(c.begin(), c.end());
    std::printf("%-24s %9.3f %9.3f %9.3f %9.3f %12lld %10lld %10lld %-15s\n", in.name,
                t[t.size() / 2], t.back(), c[c.size() / 2], c.back(),
                static_cast<long long>(g_det.last_work().ncc_macs),
                static_cast<long long>(g_det.last_work().segmented_pixels),
                static_cast<long long>(g_det.last_work().region_scan_pixels),
                d.found ? to_string(d.method) : "none");
  }
  if (all.empty()) {
    (void)std::fprintf(stderr, "bench_detector: no input named like '%s'\n", only);
    return 2;
  }
  std::sort(all.begin(), all.end());
  std::sort(all_cpu.begin(), all_cpu.end());
  std::printf(
      "all inputs, wall clock: median %.3f ms, p99 %.3f ms, worst %.3f ms (%zu detections)\n",
      all[all.size() / 2], all[all.size() * 99 / 100], all.back(), all.size());
  std::printf("all inputs, thread CPU: median %.3f ms, p99 %.3f ms, worst %.3f ms\n",
              all_cpu[all_cpu.size() / 2], all_cpu[all_cpu.size() * 99 / 100], all_cpu.back());
  return 0;
}
