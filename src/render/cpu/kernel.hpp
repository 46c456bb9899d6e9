// Internal interface between the CPU renderer and its per-instruction-set pixel kernels (the
// plain types they share with the reference backend are render/render_types.hpp's).
//
// Plain data only: the kernels are compiled several times with different target flags
// (kernel_portable.cpp everywhere, kernel_sse2.cpp, kernel_avx2.cpp, kernel_avx512.cpp on
// x86-64: HANDTRACK_HAVE_X86_KERNELS), so nothing here may instantiate a
// template or inline function that another translation unit also emits (it could be linked
// with the wrong instruction set).
#pragma once

#include <cstdint>

#include <handtrack/primitive.hpp>

#include "render/render_types.hpp"

namespace handtrack::cpu {

// The shared part's plain types, by their names here (the kernels use them unqualified).
using render::KernelCamera;
using render::KernelObservation;
using render::PixelRect;
using render::PreparedPrimitive;

struct CompareSums {
  double depth_delta;  // Σ over covered pixels of min(|o_d − r_d|, d_M) − min(o_d, d_M)
  std::int64_t and_count;
  std::int64_t or_extra;  // pixels with r_m = 1 and o_s = 0
};

struct KernelTable {
  const char* name;
  int lanes;
  /// Prepares `count` instances for `camera` (render/prepare_impl.inl built for this
  /// instruction set; results identical to render::preparePrimitive).
  void (*prepare)(const PrimitiveInstance* instances, int count, const KernelCamera& camera,
                  PreparedPrimitive* out);
  /// zbuf[y·stride + x] = +inf for (x, y) in rect.
  void (*clear)(float* zbuf, int stride, PixelRect rect);
  /// Nearest positive depth of every primitive into zbuf (min), within rect ∩ clip. Adds the
  /// number of pixel tests (vector lanes shaded) to *tests.
  void (*rasterize)(const PreparedPrimitive* prims, int count, float* zbuf, int stride,
                    PixelRect clip, std::int64_t* tests);
  /// Eq. 2 compare of zbuf against the observation over rect.
  void (*compare)(const float* zbuf, const KernelObservation& obs, PixelRect rect,
                  CompareSums* out);
};

namespace portable {
extern const KernelTable kTable;
}
#ifdef HANDTRACK_HAVE_X86_KERNELS
namespace sse2 {
extern const KernelTable kTable;
}
namespace avx2 {
extern const KernelTable kTable;
}
namespace avx512 {
extern const KernelTable kTable;
}
#endif

}  // namespace handtrack::cpu
