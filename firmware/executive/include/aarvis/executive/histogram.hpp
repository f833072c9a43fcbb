#pragma once
// Fixed-bin histogram of durations (ns): no heap, O(1) insert, quantiles to
// the bin width. Values past the last bin land in an overflow bin; the exact
// maximum is kept separately.
#include <cstdint>

namespace aarvis::executive {

class DurationHistogram {
 public:
  static constexpr int kBins = 2000;

  explicit DurationHistogram(std::int64_t bin_ns = 10'000) noexcept
      : bin_ns_(bin_ns > 0 ? bin_ns : 1) {}

  void add(std::int64_t value_ns) noexcept {
    const std::int64_t v = value_ns < 0 ? 0 : value_ns;
    const std::int64_t b = v / bin_ns_;
    counts_[b >= kBins ? kBins : static_cast<int>(b)] += 1;
    count_ += 1;
    if (count_ == 1 || v > max_) max_ = v;
  }
  void clear() noexcept { *this = DurationHistogram(bin_ns_); }

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max() const noexcept { return max_; }
  std::int64_t bin_ns() const noexcept { return bin_ns_; }
  std::uint32_t overflow() const noexcept { return counts_[kBins]; }
  std::uint32_t bin(int i) const noexcept { return (i >= 0 && i <= kBins) ? counts_[i] : 0U; }

  // Upper edge of the bin holding the q-quantile (0 < q <= 1); the exact max
  // if that bin is the overflow bin; 0 if empty.
  std::int64_t quantile(double q) const noexcept {
    if (count_ == 0) return 0;
    double want = q * static_cast<double>(count_);
    if (want < 1.0) want = 1.0;
    std::uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i) {
      seen += counts_[i];
      if (static_cast<double>(seen) >= want) {
        const std::int64_t edge = static_cast<std::int64_t>(i + 1) * bin_ns_;
        return edge < max_ ? edge : max_;
      }
    }
    return max_;
  }

 private:
  std::int64_t bin_ns_;
  std::uint32_t counts_[kBins + 1] = {};
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
};

}  // namespace aarvis::executive
