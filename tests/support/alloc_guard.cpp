// Interposed heap entry points for the allocation guard (see alloc_guard.hpp).
// Test-support code only: never linked into a flight binary.
#include "alloc_guard.hpp"

#if !defined(AARVIS_ALLOC_GUARD_WRAP)
#include <dlfcn.h>
#endif

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <new>

namespace {

struct Counters {
  std::size_t allocations;
  std::size_t frees;
  std::size_t bytes;
  int in_operator_new;  // >0 while a wrapped operator new runs
};
// Initial-exec TLS in the executable: no allocation on first access.
thread_local Counters tls_counters{0, 0, 0, 0};

void count_alloc(std::size_t size) noexcept {
  if (tls_counters.in_operator_new == 0) {
    ++tls_counters.allocations;
    tls_counters.bytes += size;
  }
}
void count_free(const void* p) noexcept {
  if (p != nullptr && tls_counters.in_operator_new == 0) ++tls_counters.frees;
}

using MallocFn = void* (*)(std::size_t);
using CallocFn = void* (*)(std::size_t, std::size_t);
using ReallocFn = void* (*)(void*, std::size_t);
using FreeFn = void (*)(void*);
using AlignedFn = void* (*)(std::size_t, std::size_t);
using PosixMemalignFn = int (*)(void**, std::size_t, std::size_t);

struct Next {
  MallocFn malloc_fn;
  CallocFn calloc_fn;
  ReallocFn realloc_fn;
  FreeFn free_fn;
  AlignedFn aligned_alloc_fn;
  AlignedFn memalign_fn;
  PosixMemalignFn posix_memalign_fn;
  MallocFn valloc_fn;
  MallocFn pvalloc_fn;
};
Next next_fns{};
bool resolving = false;

// dlsym may itself call calloc/malloc before the real ones are known; those
// few requests are served from this arena and never freed.
alignas(std::max_align_t) unsigned char bootstrap_arena[8192];
std::size_t bootstrap_used = 0;

bool from_bootstrap(const void* p) noexcept {
  const auto* c = static_cast<const unsigned char*>(p);
  return c >= bootstrap_arena && c < bootstrap_arena + sizeof bootstrap_arena;
}

void* bootstrap_alloc(std::size_t size) noexcept {
  const std::size_t a = alignof(std::max_align_t);
  const std::size_t n = (size + a - 1) / a * a;
  if (bootstrap_used + n > sizeof bootstrap_arena) return nullptr;
  void* p = bootstrap_arena + bootstrap_used;
  bootstrap_used += n;
  return p;  // static storage: already zeroed
}

#if defined(AARVIS_ALLOC_GUARD_WRAP)
// Statically linked binaries (the aarch64 tests): every reference to the
// malloc family, libc's and libstdc++'s own included, is resolved at link
// time, so the linker's --wrap routes them all here and __real_* is glibc's.
#define AARVIS_GUARD_ENTRY(name) __wrap_##name
extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void __real_free(void*);
void* __real_aligned_alloc(std::size_t, std::size_t);
void* __real_memalign(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
void* __real_valloc(std::size_t);
void* __real_pvalloc(std::size_t);
}
void resolve() noexcept {
  if (next_fns.malloc_fn != nullptr) return;
  next_fns = Next{__real_malloc,  __real_calloc,         __real_realloc,
                  __real_free,    __real_aligned_alloc,  __real_memalign,
                  __real_posix_memalign, __real_valloc,  __real_pvalloc};
}
#else
#define AARVIS_GUARD_ENTRY(name) name
// Dynamically linked binaries: forward to the next definition in lookup
// order, which is the sanitizer runtime's when one is loaded, else libc's.
template <typename Fn>
Fn lookup(const char* name) noexcept {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

void resolve() noexcept {
  if (next_fns.malloc_fn != nullptr || resolving) return;
  resolving = true;
  Next n{};
  n.malloc_fn = lookup<MallocFn>("malloc");
  n.calloc_fn = lookup<CallocFn>("calloc");
  n.realloc_fn = lookup<ReallocFn>("realloc");
  n.free_fn = lookup<FreeFn>("free");
  n.aligned_alloc_fn = lookup<AlignedFn>("aligned_alloc");
  n.memalign_fn = lookup<AlignedFn>("memalign");
  n.posix_memalign_fn = lookup<PosixMemalignFn>("posix_memalign");
  n.valloc_fn = lookup<MallocFn>("valloc");
  n.pvalloc_fn = lookup<MallocFn>("pvalloc");
  next_fns = n;
  resolving = false;
}
#endif

}  // namespace

namespace aarvis::test {

AllocCounts thread_alloc_counts() noexcept {
  return AllocCounts{tls_counters.allocations, tls_counters.frees, tls_counters.bytes};
}

AllocGuard::AllocGuard() noexcept : start_(thread_alloc_counts()) {}
std::size_t AllocGuard::allocations() const noexcept {
  return thread_alloc_counts().allocations - start_.allocations;
}
std::size_t AllocGuard::bytes() const noexcept { return thread_alloc_counts().bytes - start_.bytes; }
std::size_t AllocGuard::frees() const noexcept { return thread_alloc_counts().frees - start_.frees; }

}  // namespace aarvis::test

// ---- malloc family -------------------------------------------------------
extern "C" {

void* AARVIS_GUARD_ENTRY(malloc)(std::size_t size) {
  resolve();
  if (next_fns.malloc_fn == nullptr) return bootstrap_alloc(size);
  count_alloc(size);
  return next_fns.malloc_fn(size);
}

void* AARVIS_GUARD_ENTRY(calloc)(std::size_t n, std::size_t size) {
  resolve();
  if (next_fns.calloc_fn == nullptr) return bootstrap_alloc(n * size);
  count_alloc(n * size);
  return next_fns.calloc_fn(n, size);
}

void* AARVIS_GUARD_ENTRY(realloc)(void* p, std::size_t size) {
  resolve();
  if (from_bootstrap(p)) {  // never happens in practice; stay safe anyway
    void* q = AARVIS_GUARD_ENTRY(malloc)(size);
    if (q != nullptr) {
      const auto* src = static_cast<const unsigned char*>(p);
      auto* dst = static_cast<unsigned char*>(q);
      const std::size_t room = static_cast<std::size_t>(bootstrap_arena + sizeof bootstrap_arena - src);
      for (std::size_t i = 0; i < size && i < room; ++i) dst[i] = src[i];
    }
    return q;
  }
  count_alloc(size);
  return next_fns.realloc_fn(p, size);
}

void AARVIS_GUARD_ENTRY(free)(void* p) {
  if (p == nullptr || from_bootstrap(p)) return;
  resolve();
  count_free(p);
  next_fns.free_fn(p);
}

void* AARVIS_GUARD_ENTRY(aligned_alloc)(std::size_t alignment, std::size_t size) {
  resolve();
  count_alloc(size);
  return next_fns.aligned_alloc_fn(alignment, size);
}

void* AARVIS_GUARD_ENTRY(memalign)(std::size_t alignment, std::size_t size) {
  resolve();
  count_alloc(size);
  return next_fns.memalign_fn(alignment, size);
}

int AARVIS_GUARD_ENTRY(posix_memalign)(void** out, std::size_t alignment, std::size_t size) {
  resolve();
  count_alloc(size);
  return next_fns.posix_memalign_fn(out, alignment, size);
}

void* AARVIS_GUARD_ENTRY(valloc)(std::size_t size) {
  resolve();
  count_alloc(size);
  return next_fns.valloc_fn(size);
}

void* AARVIS_GUARD_ENTRY(pvalloc)(std::size_t size) {
  resolve();
  count_alloc(size);
  return next_fns.pvalloc_fn(size);
}

// ---- operator new / delete, wrapped at link time ---------------------------
// The linker routes every reference to operator new to __wrap_*, and
// __real_* to the definition that would otherwise have been used (CppUTest's
// leak-detecting one in test binaries, else libstdc++'s).

void* __real__Znwm(std::size_t);
void* __real__Znam(std::size_t);
void* __real__ZnwmRKSt9nothrow_t(std::size_t, const std::nothrow_t&);
void* __real__ZnamRKSt9nothrow_t(std::size_t, const std::nothrow_t&);
void* __real__ZnwmSt11align_val_t(std::size_t, std::align_val_t);
void* __real__ZnamSt11align_val_t(std::size_t, std::align_val_t);

namespace {
struct NewScope {
  explicit NewScope(std::size_t size) noexcept {
    count_alloc(size);
    ++tls_counters.in_operator_new;
  }
  ~NewScope() { --tls_counters.in_operator_new; }
  NewScope(const NewScope&) = delete;
  NewScope& operator=(const NewScope&) = delete;
};
}  // namespace

void* __wrap__Znwm(std::size_t n) { NewScope s(n); return __real__Znwm(n); }
void* __wrap__Znam(std::size_t n) { NewScope s(n); return __real__Znam(n); }
void* __wrap__ZnwmRKSt9nothrow_t(std::size_t n, const std::nothrow_t& t) {
  NewScope s(n);
  return __real__ZnwmRKSt9nothrow_t(n, t);
}
void* __wrap__ZnamRKSt9nothrow_t(std::size_t n, const std::nothrow_t& t) {
  NewScope s(n);
  return __real__ZnamRKSt9nothrow_t(n, t);
}
void* __wrap__ZnwmSt11align_val_t(std::size_t n, std::align_val_t a) {
  NewScope s(n);
  return __real__ZnwmSt11align_val_t(n, a);
}
void* __wrap__ZnamSt11align_val_t(std::size_t n, std::align_val_t a) {
  NewScope s(n);
  return __real__ZnamSt11align_val_t(n, a);
}

}  // extern "C"
