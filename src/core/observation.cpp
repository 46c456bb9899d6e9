#include <handtrack/errors.hpp>
#include <handtrack/observation.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace handtrack {

void Observation::validate() const {
  camera.validate();
  const std::size_t n =
      static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  if (depth.size() != n) {
    std::ostringstream msg;
    msg << "Observation: depth has " << depth.size() << " pixels, the camera's " << camera.width
        << "x" << camera.height << " image needs " << n;
    throw InvalidArgument(msg.str());
  }
  if (skin.size() != n) {
    std::ostringstream msg;
    msg << "Observation: skin has " << skin.size() << " pixels, the camera's " << camera.width
        << "x" << camera.height << " image needs " << n;
    throw InvalidArgument(msg.str());
  }
  if (roi.width <= 0 || roi.height <= 0 || roi.x >= camera.width || roi.y >= camera.height ||
      roi.x + roi.width <= 0 || roi.y + roi.height <= 0) {
    std::ostringstream msg;
    msg << "Observation: roi (x " << roi.x << ", y " << roi.y << ", " << roi.width << "x"
        << roi.height << ") does not overlap the " << camera.width << "x" << camera.height
        << " image";
    throw InvalidArgument(msg.str());
  }
}

void ObservationTile::validate() const {
  camera.validate();
  const std::size_t n =
      static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  if (depth.size() != n || skin.size() != n) {
    std::ostringstream msg;
    msg << "ObservationTile: depth has " << depth.size() << " and skin " << skin.size()
        << " pixels, the " << camera.width << "x" << camera.height << " tile needs " << n;
    throw InvalidArgument(msg.str());
  }
}

namespace {

// Source pixel indices whose centres lie in [start, end): the footprint of one tile pixel
// along one axis. Empty footprints (tile pixels smaller than source pixels) fall back to the
// source pixel under the tile pixel's centre.
void footprint(double start, double end, int& first, int& last) {
  first = static_cast<int>(std::ceil(start));
  last = static_cast<int>(std::ceil(end)) - 1;
  if (last < first) first = last = static_cast<int>(std::floor(0.5 * (start + end) + 0.5));
}

// The area of the tile pixel [x0, x0 + sx) × [y0, y0 + sy) (source pixel coordinates, a
// pixel i covering [i − 0.5, i + 0.5)) that is covered by skin pixels and by pixels with a depth
// reading, each source pixel weighted by its overlap; `total` includes the part outside the image.
struct Coverage {
  double skin = 0.0, depth = 0.0, total = 0.0;
};
Coverage covered(const Observation& obs, double x0, double y0, double sx, double sy) {
  Coverage c;
  const double x1 = x0 + sx, y1 = y0 + sy;
  const int w = obs.camera.width, h = obs.camera.height;
  c.total = sx * sy;
  for (int y = static_cast<int>(std::floor(y0 + 0.5)); y <= static_cast<int>(std::ceil(y1 - 0.5));
       ++y) {
    const double oy = std::min(y1, y + 0.5) - std::max(y0, y - 0.5);
    if (oy <= 0.0 || y < 0 || y >= h) continue;
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    for (int x = static_cast<int>(std::floor(x0 + 0.5)); x <= static_cast<int>(std::ceil(x1 - 0.5));
         ++x) {
      const double ox = std::min(x1, x + 0.5) - std::max(x0, x - 0.5);
      if (ox <= 0.0 || x < 0 || x >= w) continue;
      const std::size_t i = row + static_cast<std::size_t>(x);
      const double a = ox * oy;
      if (obs.skin[i] != 0) c.skin += a;
      const float d = obs.depth[i];
      if (std::isfinite(d) && d > 0.0F) c.depth += a;
    }
  }
  return c;
}

// makeTile() and makeCoverageTile(): `coverage` picks the rule (the public comments).
void fillTile(const Observation& obs, int tile_width, int tile_height, ObservationTile& tile,
              std::vector<float>& scratch, bool coverage) {
  if (tile_width < 1 || tile_height < 1) {
    std::ostringstream msg;
    msg << (coverage ? "makeCoverageTile" : "makeTile") << ": tile size must be at least 1x1, got "
        << tile_width << "x" << tile_height;
    throw InvalidArgument(msg.str());
  }
  obs.validate();
  tile.camera = obs.camera.tileCamera(obs.roi, tile_width, tile_height);
  const std::size_t n =
      static_cast<std::size_t>(tile_width) * static_cast<std::size_t>(tile_height);
  tile.depth.assign(n, 0.0F);
  tile.skin.assign(n, 0);

  const double sx = static_cast<double>(obs.roi.width) / tile_width;
  const double sy = static_cast<double>(obs.roi.height) / tile_height;
  const int w = obs.camera.width;
  const int h = obs.camera.height;
  // The readings under one tile pixel: at most its footprint (clipped to the image), which for
  // an ROI within the image is at most a whole-image ROI's. Reserved for that, so that an ROI
  // larger than any before does not allocate in the middle of a run.
  const auto span = [](double scale, int image) {
    return static_cast<std::size_t>(std::min(std::ceil(scale) + 1.0, static_cast<double>(image)));
  };
  const std::size_t most = span(std::max(sx, static_cast<double>(w) / tile_width), w) *
                           span(std::max(sy, static_cast<double>(h) / tile_height), h);
  if (scratch.capacity() < most) scratch.reserve(most);
  for (int ty = 0; ty < tile_height; ++ty) {
    int y0 = 0, y1 = 0;
    footprint(obs.roi.y - 0.5 + ty * sy, obs.roi.y - 0.5 + (ty + 1) * sy, y0, y1);
    for (int tx = 0; tx < tile_width; ++tx) {
      int x0 = 0, x1 = 0;
      footprint(obs.roi.x - 0.5 + tx * sx, obs.roi.x - 0.5 + (tx + 1) * sx, x0, x1);
      const int total = (x1 - x0 + 1) * (y1 - y0 + 1);
      int skin = 0;
      scratch.clear();
      for (int y = std::max(y0, 0); y <= std::min(y1, h - 1); ++y) {
        const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        for (int x = std::max(x0, 0); x <= std::min(x1, w - 1); ++x) {
          const std::size_t i = row + static_cast<std::size_t>(x);
          skin += obs.skin[i] != 0 ? 1 : 0;
          const float d = obs.depth[i];
          if (std::isfinite(d) && d > 0.0F) scratch.push_back(d);
        }
      }
      const std::size_t t = static_cast<std::size_t>(ty) * static_cast<std::size_t>(tile_width) +
                            static_cast<std::size_t>(tx);
      bool is_skin = 2 * skin >= total;
      bool has_depth = 2 * static_cast<int>(scratch.size()) >= total;
      if (coverage) {
        const Coverage c =
            covered(obs, obs.roi.x - 0.5 + tx * sx, obs.roi.y - 0.5 + ty * sy, sx, sy);
        // A tie (exactly half covered, as where the ROI is an even multiple of the tile and an
        // edge runs along a pixel boundary) goes to alternate sides, checkerboard-wise.
        const bool tie_in = ((tx + ty) & 1) == 0;
        is_skin = c.skin > 0.5 * c.total || (c.skin == 0.5 * c.total && tie_in && c.skin > 0.0);
        has_depth =
            c.depth > 0.5 * c.total || (c.depth == 0.5 * c.total && tie_in && c.depth > 0.0);
      }
      tile.skin[t] = is_skin ? 1 : 0;
      if (has_depth && !scratch.empty()) {
        // Lower median: always one of the readings.
        const auto mid = scratch.begin() + static_cast<std::ptrdiff_t>((scratch.size() - 1) / 2);
        std::nth_element(scratch.begin(), mid, scratch.end());
        tile.depth[t] = *mid;
      }
    }
  }
}

}  // namespace

ObservationTile makeTile(const Observation& obs, int tile_width, int tile_height) {
  ObservationTile tile;
  std::vector<float> valid;
  makeTile(obs, tile_width, tile_height, tile, valid);
  return tile;
}

void makeTile(const Observation& obs, int tile_width, int tile_height, ObservationTile& tile,
              std::vector<float>& scratch) {
  fillTile(obs, tile_width, tile_height, tile, scratch, false);
}

ObservationTile makeCoverageTile(const Observation& obs, int tile_width, int tile_height) {
  ObservationTile tile;
  std::vector<float> valid;
  makeCoverageTile(obs, tile_width, tile_height, tile, valid);
  return tile;
}

void makeCoverageTile(const Observation& obs, int tile_width, int tile_height,
                      ObservationTile& tile, std::vector<float>& scratch) {
  fillTile(obs, tile_width, tile_height, tile, scratch, true);
}

}  // namespace handtrack
