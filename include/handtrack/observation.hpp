// Observation: what the tracker fits a hand hypothesis to, after the paper's Sec. 2.1: a skin
// mask o_s and a depth map o_d (mm, 0 = no reading) of one frame, the camera that took it, and
// the region of interest holding the hand.
//
// Building an Observation from raw RGB-D frames (skin detection, blob selection, depth
// windowing) is ObservationBuilder's job; here is the data type and the per-frame resampling of
// the ROI to the small tile every hypothesis is rendered into (makeTile).
#pragma once

#include <cstdint>
#include <vector>

#include <handtrack/camera.hpp>
#include <handtrack/export.hpp>

namespace handtrack {

/// One frame's segmented observation at full resolution. Images are row-major,
/// width × height of `camera`.
/// Threads: a plain value; makeTile() reads it and writes only the caller's tile, so distinct tiles
/// may be made concurrently from one Observation.
struct HANDTRACK_EXPORT Observation {
  CameraIntrinsics camera;
  /// o_d: depth in mm; 0 (or any value <= 0, or non-finite) means no reading / not hand.
  std::vector<float> depth;
  /// o_s: 1 where the pixel is (hand) skin, 0 elsewhere.
  std::vector<std::uint8_t> skin;
  /// Region holding the hand; the tile is cut from here.
  RegionOfInterest roi;

  /// Throws InvalidArgument naming what is wrong: invalid camera, image sizes that do not
  /// match the camera, an ROI that does not overlap the image.
  void validate() const;
};

/// The ROI of an Observation resampled to the renderer's tile, with the matching tile camera.
/// Rendering a hypothesis with `camera` lines up with `depth` / `skin` pixel for pixel.
struct HANDTRACK_EXPORT ObservationTile {
  CameraIntrinsics camera;         ///< tile camera: width × height = the tile size
  std::vector<float> depth;        ///< mm, 0 = missing
  std::vector<std::uint8_t> skin;  ///< 0 / 1

  int width() const { return camera.width; }
  int height() const { return camera.height; }

  /// Throws InvalidArgument unless the camera is valid and both images have its size.
  void validate() const;
};

/// Resamples observation.roi to a tile of tile_width × tile_height pixels (docs/method.md):
///  - skin: a tile pixel is skin when at least half of the source pixels it covers are skin;
///  - depth: the median of the *valid* source readings it covers, or 0 when fewer than half of
///    them are valid; missing readings are never averaged into valid ones, and the median picks
///    a depth that exists at a depth edge instead of inventing one between the surfaces.
/// Source pixels outside the image count as missing and not skin. A tile pixel smaller than a
/// source pixel takes the source pixel under its centre.
/// Throws InvalidArgument for a tile size < 1 or an invalid observation.
HANDTRACK_EXPORT ObservationTile makeTile(const Observation& observation, int tile_width,
                                          int tile_height);
/// The same into `tile`, reusing its buffers; `scratch` holds the readings under one tile pixel.
/// Once both have grown to the sizes of a loop's frames, a call allocates nothing (the Tracker
/// keeps one of each).
HANDTRACK_EXPORT void makeTile(const Observation& observation, int tile_width, int tile_height,
                               ObservationTile& tile, std::vector<float>& scratch);

/// makeTile() with each tile pixel decided by the share of its *area* that is covered, the
/// source pixels taken as unit squares weighted by their overlap with it: skin where skin
/// pixels cover more than half of it, a reading (the same median as makeTile()'s) where pixels
/// with a reading cover more than half; an exact half goes to alternate sides, checkerboard-wise
/// over the tile. makeTile() counts the source pixels whose centres lie in the tile pixel and
/// takes a tie as covered, which widens a silhouette by about half a source pixel on each side
/// wherever a tile pixel spans an even number of source pixels: on the synthetic sequence, at
/// 1.9–2.9 source pixels per tile pixel, its hand silhouette is 0.8–2.0 % larger than the hand
/// rendered straight into the tile, this one's within 0.15 % (docs/calibration.md, "Why the
/// tiles weigh area"). The ShapeCalibrator fits on these tiles; the Tracker keeps makeTile()
/// (its published figures were measured with it). Same errors as makeTile().
HANDTRACK_EXPORT ObservationTile makeCoverageTile(const Observation& observation, int tile_width,
                                                  int tile_height);
/// The same into `tile`, reusing its buffers (as makeTile()'s).
HANDTRACK_EXPORT void makeCoverageTile(const Observation& observation, int tile_width,
                                       int tile_height, ObservationTile& tile,
                                       std::vector<float>& scratch);

}  // namespace handtrack
