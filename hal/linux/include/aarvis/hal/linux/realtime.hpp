#pragma once
// Real-time set-up of the flight process, done once at init: SCHED_FIFO
// priority, mlockall, CPU affinity and a prefaulted stack. Each step is
// optional; a step the process has no privilege for degrades with a warning
// on stderr (the firmware keeps running with normal scheduling) and is
// reported, so the executive can publish it.
#include <cstddef>
#include <cstdint>

namespace aarvis::hal::lnx {

struct RealtimeConfig {
  int fifo_priority = 0;                 // 1..99: SCHED_FIFO at this priority; 0: unchanged
  bool lock_memory = false;              // mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;                          // >= 0: pin the calling thread to this CPU
  std::size_t prefault_stack_bytes = 0;  // touch this much stack now (<= kMaxPrefaultStack)
};

constexpr std::size_t kMaxPrefaultStack = std::size_t{1} << 20;  // 1 MiB

enum class RtStep : std::uint8_t {
  NotRequested,
  Applied,
  NoPrivilege,  // EPERM/EACCES (or RLIMIT_RTPRIO/RLIMIT_MEMLOCK too low): degraded
  Failed,       // other error (invalid CPU, priority out of range...): degraded
};

struct RealtimeReport {
  RtStep scheduler = RtStep::NotRequested;
  RtStep memory_lock = RtStep::NotRequested;
  RtStep affinity = RtStep::NotRequested;
  RtStep stack_prefault = RtStep::NotRequested;
  int scheduler_errno = 0;
  int memory_lock_errno = 0;
  int affinity_errno = 0;
  // True when every requested step was applied.
  bool all_applied() const noexcept;
};

// Applies the configuration to the calling thread/process. Writes one warning
// line per degraded step to stderr when `warn` is true. Never aborts.
RealtimeReport apply_realtime(const RealtimeConfig& config, bool warn = true) noexcept;

const char* to_string(RtStep step) noexcept;

}  // namespace aarvis::hal::lnx
