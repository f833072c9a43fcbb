// bench_sim: rendering throughput of the synthetic camera (frames/s, one
// core), per scenario, at 640x480 unless given WxH, at 30 Hz. Rendering
// only: no disk.
//   bench_sim [WxH]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "aarvis/sim/scenario.hpp"

int main(int argc, char** argv) {
  using namespace aarvis::sim;
  Options opt;
  // The published figures (docs/results/simulator.md) are of the 30 Hz frame
  // sets: the cost per frame does not depend on the rate, the frame count does.
  opt.rate_hz = 30.0;
  char* end = nullptr;
  if (argc > 1) {
    opt.width = static_cast<int>(std::strtol(argv[1], &end, 10));
    opt.height = *end == 'x' ? static_cast<int>(std::strtol(end + 1, &end, 10)) : 0;
  }
  if (argc > 1 && (*end != '\0' || opt.width <= 0 || opt.height <= 0)) {
    (void)std::fprintf(stderr, "usage: bench_sim [WxH]\n");
    return 2;
  }
  std::printf("bench_sim: %dx%d, all frames of each scenario, one core\n", opt.width, opt.height);
  std::printf("%-10s %7s %10s %10s %10s %9s\n", "scenario", "frames", "median_ms", "p95_ms",
              "max_ms", "fps(mean)");
  for (const char* name : {"light", "moderate", "x-2000", "wave-20", "spiral"}) {
    std::unique_ptr<Scenario> sc = Scenario::make(name, opt);
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(sc->width()) *
                                  static_cast<std::size_t>(sc->height()));
    const aarvis::imaging::ImageU8 view(buf.data(), sc->width(), sc->height());
    std::vector<double> ms;
    double total = 0.0;
    unsigned checksum = 0;
    for (int i = 0; i < sc->frame_count(); ++i) {
      TruthRow row;
      const auto t0 = std::chrono::steady_clock::now();
      sc->render(i, view, row);
      const double d =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ms.push_back(d);
      total += d;
      checksum += buf[static_cast<std::size_t>(i) % buf.size()];
    }
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double p95 = sorted[sorted.size() * 95 / 100];
    std::printf("%-10s %7d %10.3f %10.3f %10.3f %9.1f   (checksum %u)\n", name, sc->frame_count(),
                median, p95, sorted.back(), 1000.0 * sc->frame_count() / total, checksum);
  }
  return 0;
}
