// The replaced allocation functions behind allocation_counter.hpp. operator new counts itself and
// takes its memory from the C library's allocator directly, so an allocation is counted once,
// whether it comes through new or malloc.
#include "allocation_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#include <execinfo.h>
#include <unistd.h>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || \
    __has_feature(thread_sanitizer)
#define HANDTRACK_BENCH_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HANDTRACK_BENCH_SANITIZED 1
#endif
// glibc's own entry points: the interposed malloc family forwards to them.
#if defined(__GLIBC__) && !defined(HANDTRACK_BENCH_SANITIZED)
#define HANDTRACK_BENCH_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}
#endif

namespace {

std::atomic<std::int64_t> g_new{0};
std::atomic<std::int64_t> g_malloc{0};
std::atomic<bool> g_trace{false};
std::atomic<int> g_trace_left{0};
thread_local bool t_in_trace = false;  // backtrace() may allocate: do not trace that

void maybeTrace() {
  if (!g_trace.load(std::memory_order_relaxed) || t_in_trace) return;
  if (g_trace_left.fetch_sub(1, std::memory_order_relaxed) <= 0) return;
  t_in_trace = true;
  void* frames[32];
  const int n = backtrace(frames, 32);
  static const char kHeader[] = "--- allocation in a traced stretch:\n";
  if (write(STDERR_FILENO, kHeader, sizeof kHeader - 1) < 0) {
    // nothing to do: a diagnostic that cannot be written is lost
  }
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  t_in_trace = false;
}

void* rawAlloc(std::size_t n) {
#ifdef HANDTRACK_BENCH_COUNT_MALLOC
  return __libc_malloc(n == 0 ? 1 : n);
#else
  return std::malloc(n == 0 ? 1 : n);
#endif
}

void* rawAlignedAlloc(std::size_t n, std::size_t align) {
#ifdef HANDTRACK_BENCH_COUNT_MALLOC
  return __libc_memalign(align, n == 0 ? 1 : n);
#else
  void* p = nullptr;
  return posix_memalign(&p, align, n == 0 ? 1 : n) == 0 ? p : nullptr;
#endif
}

void rawFree(void* p) {
#ifdef HANDTRACK_BENCH_COUNT_MALLOC
  __libc_free(p);
#else
  std::free(p);
#endif
}

void* countedNew(std::size_t n) {
  g_new.fetch_add(1, std::memory_order_relaxed);
  maybeTrace();
  if (void* p = rawAlloc(n)) return p;
  throw std::bad_alloc();
}

void* countedAlignedNew(std::size_t n, std::align_val_t align) {
  g_new.fetch_add(1, std::memory_order_relaxed);
  maybeTrace();
  if (void* p = rawAlignedAlloc(n, static_cast<std::size_t>(align))) return p;
  throw std::bad_alloc();
}

}  // namespace

namespace handtrack::bench {

AllocationCount allocationCount() {
  AllocationCount c;
  c.operator_new = g_new.load(std::memory_order_relaxed);
  c.malloc = g_malloc.load(std::memory_order_relaxed);
  return c;
}

bool countsMalloc() {
#ifdef HANDTRACK_BENCH_COUNT_MALLOC
  return true;
#else
  return false;
#endif
}

void setAllocationTraceLimit(int limit) {
  // The first backtrace() loads the unwinder (it allocates): do it before tracing starts.
  t_in_trace = true;
  void* frame[2];
  backtrace(frame, 2);
  t_in_trace = false;
  g_trace_left.store(limit, std::memory_order_relaxed);
}

void traceAllocations(bool on) { g_trace.store(on, std::memory_order_relaxed); }

}  // namespace handtrack::bench

// GCC 12 with sanitizers flags free() on memory from this operator new as mismatched; it is
// not (both sides are the C library's allocator).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t n) { return countedNew(n); }
void* operator new[](std::size_t n) { return countedNew(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return countedNew(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return operator new(n, std::nothrow);
}
void* operator new(std::size_t n, std::align_val_t a) { return countedAlignedNew(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return countedAlignedNew(n, a); }
void operator delete(void* p) noexcept { rawFree(p); }
void operator delete[](void* p) noexcept { rawFree(p); }
void operator delete(void* p, std::size_t) noexcept { rawFree(p); }
void operator delete[](void* p, std::size_t) noexcept { rawFree(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { rawFree(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { rawFree(p); }
void operator delete(void* p, std::align_val_t) noexcept { rawFree(p); }
void operator delete[](void* p, std::align_val_t) noexcept { rawFree(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { rawFree(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { rawFree(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#ifdef HANDTRACK_BENCH_COUNT_MALLOC
// glibc supports replacing malloc in the executable (its manual, "Replacing malloc"): these
// definitions take precedence over libc's for every library of the process (OpenCV, Eigen's
// aligned_malloc, libstdc++), and forward to glibc's allocator.
extern "C" {
void* malloc(std::size_t n) {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  maybeTrace();
  return __libc_malloc(n);
}
void free(void* p) { __libc_free(p); }
void* calloc(std::size_t count, std::size_t size) {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  maybeTrace();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t n) {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  maybeTrace();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  g_malloc.fetch_add(1, std::memory_order_relaxed);
  maybeTrace();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) { return memalign(align, n); }
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  if (align < sizeof(void*) || (align & (align - 1)) != 0) return EINVAL;
  void* p = memalign(align, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) { return memalign(static_cast<std::size_t>(sysconf(_SC_PAGESIZE)), n); }
}
#endif
