// The observation tile in the padded float layout the pixel kernels read, shared by the CPU
// and reference backends.
#pragma once

#include <cstdint>
#include <vector>

#include <handtrack/observation.hpp>
#include <handtrack/renderer.hpp>

#include "render/render_types.hpp"

namespace handtrack::render {

struct PaddedObservation {
  CameraIntrinsics camera;
  int stride = 0;
  std::vector<float> depth;  // 0 = missing
  std::vector<float> skin;   // 0 / 1
  CompareThresholds thresholds;
  double base_depth = 0.0;     // Σ min(o_d, d_M): the depth sum of an empty render
  std::int64_t base_skin = 0;  // Σ o_s: the or-sum of an empty render

  /// Copies `tile`, which Renderer::setObservation() has validated (as the thresholds); `pad`
  /// extra floats per row (>= the widest vector).
  void assign(const ObservationTile& tile, const CompareThresholds& thresholds, int pad);
  KernelObservation view() const;
};

}  // namespace handtrack::render
