// The CPU renderer's pixel kernels built for sse2 (4 floats per vector); see kernel_impl.inl.
#define HT_ISA sse2
#define HT_LANES 4
#include "render/cpu/kernel_impl.inl"
