// The CPU renderer's pixel kernels without instruction-set intrinsics (4 floats per vector, GCC
// vector extensions lowered by the compiler to whatever the target has: NEON, SSE2 or scalar
// code), built on every architecture and the only ones off x86-64; see kernel_impl.inl. Its
// multiply-adds are exact fmaf, as the reference backend's std::fma.
#define HT_ISA portable
#define HT_LANES 4
#define HT_PORTABLE 1
#include "render/cpu/kernel_impl.inl"
