// The CPU renderer's pixel kernels built for avx512 (16 floats per vector); see kernel_impl.inl.
#define HT_ISA avx512
#define HT_LANES 16
#include "render/cpu/kernel_impl.inl"
