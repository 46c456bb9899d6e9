// Depth-surface segmentation for the ObservationBuilder's depth and combined methods
// (include/handtrack/observation_builder.hpp, docs/observation.md "Real scenes").
//
//  1. Cells. The depth map is divided into kCellPx × kCellPx cells; a cell's depth is its nearest
//     reading (so a cell on an edge belongs to the nearer surface) and its weight the number of
//     readings in it.
//  2. Surfaces. 4-neighbouring cells whose depths differ by at most
//     max(surface_jump_mm, surface_jump_fraction · z) join one surface (union-find): a depth jump
//     larger than that (the hand in front of the face or the torso) separates surfaces.
//  3. Selection. Parts of surfaces are grown geodesically (Dijkstra over 8-neighbouring cells of
//     one surface, edges weighted by 3D distance), so that a forearm joining the torso far from
//     the hand does not bring the torso in. With a prior (the previous hand), the part within
//     hand_radius_mm of the cell nearest the previous palm centre, when that cell is within
//     prior_gate_mm of it (the radius grows by that cell's distance from the centre).
//     Otherwise seeds are the local depth minima of solid cells (most pixels
//     read), nearest first; a seed's part within search_radius_mm is a candidate when it looks
//     like a hand with a little forearm: its metric area (Σ readings × z² / (fx fy)) lies in
//     [min_hand_area_mm2, max_hand_area_mm2], the surface leaves it (or the image) along at most
//     max_frontier_mm of frontier, and the seed lies at least min_seed_depth_mm from that
//     frontier. Candidates rank by skin evidence (combined: enough informative pixels with
//     P(skin) >= high; saturated, near-white and very dark pixels are unknown, not non-skin),
//     then by being fully in view (seed at least twice min_seed_depth_mm from the frontier),
//     then by nearness.
//  4. Region. At full resolution, a reading belongs to the hand when its cell is in the grown
//     part and it lies at most max(surface jump, attach_behind_mm) behind its cell's nearest
//     reading (the palm behind a finger in one cell stays; the background beyond an edge cell,
//     further behind, goes). Readings of frontier cells are marked 2 (the forearm's end for the
//     wrist cut).
//  5. Wrist cut (wrist_cut.hpp): the region is cut at the previous pose's wrist plane, or, with
//     no prior, where its width narrows to a wrist along its principal axis.
//
// Cost: one pass over the depth map for the cells (19 200 cells at 640 × 480), union-find over
// the cells, a few geodesic growths of a few hundred cells, then work inside the chosen region's
// bounding box only.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <handtrack/camera.hpp>
#include <handtrack/observation_builder.hpp>
#include <handtrack/skin_detector.hpp>

namespace handtrack::detail {

/// Side of a cell in pixels.
inline constexpr int kCellPx = 4;

// Sets every pixel of `image` to zero, as setTo(0) does, without its allocation: with OpenCV
// 4.6, cv::Mat::setTo(scalar) calls new[] on every call (seen by handtrack_bench --mode soak
// --trace-allocations), and the builder clears whole images every frame.
inline void zeroImage(cv::Mat& image) {
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * image.elemSize();
  for (int y = 0; y < image.rows; ++y) std::memset(image.ptr(y), 0, row_bytes);
}

/// Whether a colour tells anything about skin: saturated (a channel >= 250), near-white (all
/// channels >= 230) and very dark (all channels < 40) pixels do not.
inline bool colorIsInformative(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  const int hi = std::max({int{b}, int{g}, int{r}});
  const int lo = std::min({int{b}, int{g}, int{r}});
  return hi < 250 && lo < 230 && hi >= 40;
}

/// How the hand region was chosen.
struct SurfaceChoice {
  bool found = false;
  bool from_prior = false;      ///< chosen as the surface nearest the previous hand
  bool skin_checked = false;    ///< colour evidence was weighed (combined with a colour image)
  bool skin_seen = false;       ///< the chosen surface showed skin (combined)
  int surfaces = 0;             ///< surfaces of at least min cells
  int candidates = 0;           ///< hand-sized candidates (no prior)
  double area_mm2 = 0.0;        ///< metric area of the kept part of the surface
  double skin_fraction = -1.0;  ///< skin / informative pixels of the chosen part; -1: not measured
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< centre of the ball
  double radius_mm = 0.0;                            ///< geodesic radius of the grown part
};

/// The steps 1–4 above, with their scratch buffers (reused: no allocation once warm).
class DepthSegmenter {
 public:
  /// depth_mm: CV_32FC1 of camera's size. color: 8UC3 BGR of the same size, or empty.
  /// skin: used only when color is given and use_skin. region_out: 8UC1 of the image's size,
  /// 0 = not the hand, 1 = the hand, 2 = the hand at the frontier of the grown part (the surface
  /// goes on beyond it: where the forearm leaves); all zero when nothing was found. box_out:
  /// bounding box of the region's pixels.
  void segment(const cv::Mat& depth_mm, const cv::Mat& color, bool use_skin,
               const SkinDetector& skin, const SkinThresholds& thresholds,
               const CameraIntrinsics& camera, const std::optional<HandPrior>& prior,
               const ObservationBuilderOptions& options, cv::Mat& region_out, cv::Rect& box_out,
               SurfaceChoice& choice);

  /// Surface label of every cell (CV_32SC1, -1 = no reading), for pictures.
  const cv::Mat& cellLabels() const { return cell_labels_; }

 private:
  int find(int i);
  double jump(float z, const ObservationBuilderOptions& o) const;
  // Grows the part of a surface within geodesic distance `radius` (along the surface, through
  // 8-neighbouring cells) of `start`: reached_ lists its cells, dist_ holds their distances.
  // Returns its metric area; cell_box is its bounding box in cells.
  double grow(int start, double radius, const CameraIntrinsics& camera, cv::Rect* cell_box);
  // Adds to reached_ the cells of surfaces no larger than a hand that touch it and are not far
  // behind it (fingers separated from the palm by a depth jump), within radius of the start in 3D.
  void attachOccluders(int start, double radius, const CameraIntrinsics& camera,
                       const ObservationBuilderOptions& options, cv::Rect& cell_box);
  // Marks frontier_ for the cells of reached_ (1 = inside, 2 = frontier: a same-surface
  // neighbour was not reached, or the image border) and returns the frontier's length in mm;
  // open_distance_ is then the geodesic distance of the nearest frontier cell.
  double frontierLength(const CameraIntrinsics& camera);
  // Skin / informative pixels of the readings of the cells in reached_.
  void skinEvidence(const cv::Mat& depth_mm, const cv::Mat& color, const SkinDetector& skin,
                    const SkinThresholds& thresholds, const CameraIntrinsics& camera,
                    const ObservationBuilderOptions& options, std::int64_t& skin_pixels,
                    std::int64_t& informative) const;
  Eigen::Vector3d cellPoint(int cell, const CameraIntrinsics& camera) const;
  // The 8 neighbours of a cell (-1 outside the grid).
  void neighbours8(int cx, int cy, int* out) const;

  int cols_ = 0, rows_ = 0;
  std::vector<float> cell_z_;
  std::vector<Eigen::Vector3f> cell_xyz_;  // cell centres in 3D (mm)
  std::vector<std::uint16_t> cell_count_;
  std::vector<int> parent_;
  std::vector<int> label_of_root_;
  cv::Mat cell_labels_;
  std::vector<int> surface_cells_;    // cells per surface
  std::vector<double> surface_area_;  // metric area per surface, mm²
  std::vector<int> order_;            // seeds, nearest first
  std::vector<float> dist_;           // geodesic distance per cell (inf = not reached)
  std::vector<int> reached_;          // cells of the last grow()
  std::vector<std::pair<float, int>> heap_;
  std::vector<std::uint8_t> frontier_;  // per cell: 1 = reached, 2 = reached at the frontier
  double open_distance_ = 0.0;          // geodesic distance of the nearest frontier cell
  std::vector<int> marked_;             // cells frontier_ marks
  std::vector<std::uint8_t> covered_;   // cells of rejected parts (no seed there)
  cv::Mat seed_z_, seed_min_, seed_row_min_;

  // dst = the minimum of src over the (2k+1)² cells around each cell, the border replicated.
  static void minFilter(const cv::Mat& src, int k, cv::Mat& row_min, cv::Mat& dst);
};

}  // namespace handtrack::detail
