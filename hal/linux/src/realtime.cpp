#include "aarvis/hal/linux/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace aarvis::hal::lnx {
namespace {

constexpr std::size_t kPrefaultChunk = std::size_t{4} * 1024U;  // one frame each, under the stack bound

RtStep classify(int err) noexcept {
  return (err == EPERM || err == EACCES || err == ENOMEM) ? RtStep::NoPrivilege : RtStep::Failed;
}

// Touches `bytes` of stack below the caller, chunk by chunk. The read after
// the recursive call keeps it from being turned into a loop that reuses one
// frame. Depth <= kMaxPrefaultStack / kPrefaultChunk.
// noinline: an inlined recursion would merge frames past the stack bound.
// NOLINTNEXTLINE(misc-no-recursion): bounded by kMaxPrefaultStack / kPrefaultChunk
__attribute__((noinline)) unsigned prefault(std::size_t bytes) noexcept {
  volatile unsigned char chunk[kPrefaultChunk];
  for (std::size_t i = 0; i < kPrefaultChunk; i += 256) {
    chunk[i] = static_cast<unsigned char>(i);
  }
  chunk[kPrefaultChunk - 1] = 1;
  unsigned below = 0;
  if (bytes > kPrefaultChunk) {
    below = prefault(bytes - kPrefaultChunk);
  }
  return below + chunk[kPrefaultChunk - 1];
}

void warn_line(bool warn, const char* what, int err, const char* hint) noexcept {
  if (warn) {
    static_cast<void>(std::fprintf(stderr, "aarvis rt: warning: %s failed (%s): %s\n", what,
                                   std::strerror(err), hint));
  }
}

}  // namespace

bool RealtimeReport::all_applied() const noexcept {
  const auto bad = [](RtStep s) noexcept {
    return s == RtStep::NoPrivilege || s == RtStep::Failed;
  };
  return !bad(scheduler) && !bad(memory_lock) && !bad(affinity) && !bad(stack_prefault);
}

RealtimeReport apply_realtime(const RealtimeConfig& config, bool warn) noexcept {
  RealtimeReport r{};
  if (config.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_lock = RtStep::Applied;
    } else {
      r.memory_lock_errno = errno;
      r.memory_lock = classify(r.memory_lock_errno);
      warn_line(warn, "mlockall(MCL_CURRENT|MCL_FUTURE)", r.memory_lock_errno,
                "pages may fault in the loop; run as root or raise RLIMIT_MEMLOCK "
                "(ulimit -l unlimited / LimitMEMLOCK=infinity)");
    }
  }
  if (config.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (config.cpu >= CPU_SETSIZE) {
      r.affinity = RtStep::Failed;
      r.affinity_errno = EINVAL;
      warn_line(warn, "CPU affinity", EINVAL, "CPU index out of range; not pinned");
    } else {
      CPU_SET(static_cast<std::size_t>(config.cpu), &set);
      if (sched_setaffinity(0, sizeof(set), &set) == 0) {
        r.affinity = RtStep::Applied;
      } else {
        r.affinity_errno = errno;
        r.affinity = classify(r.affinity_errno);
        warn_line(warn, "sched_setaffinity", r.affinity_errno,
                  "not pinned; check the CPU exists and is in the allowed set (cpuset)");
      }
    }
  }
  if (config.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = config.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) {
      r.scheduler = RtStep::Applied;
    } else {
      r.scheduler_errno = errno;
      r.scheduler = r.scheduler_errno == EINVAL ? RtStep::Failed : classify(r.scheduler_errno);
      warn_line(warn, "sched_setscheduler(SCHED_FIFO)", r.scheduler_errno,
                "running SCHED_OTHER; run as root, grant CAP_SYS_NICE or raise RLIMIT_RTPRIO "
                "(LimitRTPRIO=), priority must be 1..99");
    }
  }
  if (config.prefault_stack_bytes > 0) {
    const std::size_t n = config.prefault_stack_bytes < kMaxPrefaultStack
                              ? config.prefault_stack_bytes
                              : kMaxPrefaultStack;
    static_cast<void>(prefault(n));
    r.stack_prefault = RtStep::Applied;
    if (n < config.prefault_stack_bytes && warn) {
      static_cast<void>(
          std::fprintf(stderr, "aarvis rt: warning: stack prefault capped at %zu bytes\n", n));
    }
  }
  return r;
}

const char* to_string(RtStep step) noexcept {
  switch (step) {
    case RtStep::NotRequested:
      return "not-requested";
    case RtStep::Applied:
      return "applied";
    case RtStep::NoPrivilege:
      return "no-privilege";
    case RtStep::Failed:
      return "failed";
  }
  return "unknown";
}

}  // namespace aarvis::hal::lnx
