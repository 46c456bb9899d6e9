// The CPU renderer's pixel kernels built for avx2 (8 floats per vector); see kernel_impl.inl.
#define HT_ISA avx2
#define HT_LANES 8
#include "render/cpu/kernel_impl.inl"
