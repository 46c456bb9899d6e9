#include "render/observation_layout.hpp"

#include <cmath>

namespace handtrack::render {

void PaddedObservation::assign(const ObservationTile& tile, const CompareThresholds& t, int pad) {
  camera = tile.camera;
  thresholds = t;
  const int w = tile.camera.width, h = tile.camera.height;
  stride = w + pad;
  depth.assign(static_cast<std::size_t>(stride) * static_cast<std::size_t>(h), 0.0F);
  skin.assign(depth.size(), 0.0F);
  base_depth = 0.0;
  base_skin = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t src =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      const std::size_t dst = static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) +
                              static_cast<std::size_t>(x);
      const float d = tile.depth[src];
      depth[dst] = std::isfinite(d) && d > 0.0F ? d : 0.0F;
      skin[dst] = tile.skin[src] != 0 ? 1.0F : 0.0F;
      base_depth += static_cast<double>(depth[dst] < t.d_M ? depth[dst] : t.d_M);
      base_skin += tile.skin[src] != 0 ? 1 : 0;
    }
  }
}

KernelObservation PaddedObservation::view() const {
  return {depth.data(), skin.data(),    camera.width,  camera.height,
          stride,       thresholds.d_m, thresholds.d_M};
}

}  // namespace handtrack::render
