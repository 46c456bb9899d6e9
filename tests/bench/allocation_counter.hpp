// Counts the heap allocations of the whole process, for the soak (--mode soak) of
// handtrack_bench: allocation_counter.cpp replaces the global operator new / delete and, where
// the C library allows it (glibc without sanitizers), interposes malloc and its family too, so
// that Eigen's and OpenCV's buffers (which come from malloc, not from operator new) are counted
// as well. Only handtrack_bench links that file.
//
// The counters are process-wide and count every thread (the CPU renderer's workers included):
// read them around a stretch of work that runs while no other thread of the program allocates.
#pragma once

#include <cstdint>

namespace handtrack::bench {

struct AllocationCount {
  std::int64_t operator_new = 0;  ///< calls of any global operator new / new[]
  std::int64_t malloc = 0;        ///< malloc, calloc, realloc, memalign and the like (not via new)
  std::int64_t total() const { return operator_new + malloc; }
};

/// The allocations since the program started.
AllocationCount allocationCount();

/// Whether malloc and its family are counted (false under sanitizers or a C library other than
/// glibc: then only operator new is).
bool countsMalloc();

/// Allows at most `limit` call stacks to be printed by traceAllocations() in all.
void setAllocationTraceLimit(int limit);

/// While on (on this thread or any other), every counted allocation prints its call stack
/// (backtrace_symbols_fd: `binary(+offset)`, for addr2line -f -C -e binary offset) to stderr,
/// within the limit. For finding what allocates in a loop meant to be free of it.
void traceAllocations(bool on);

}  // namespace handtrack::bench
