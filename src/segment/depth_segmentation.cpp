// Depth-surface segmentation (depth_segmentation.hpp).
#include "segment/depth_segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>

namespace handtrack::detail {

namespace {

// Pixel-centre coordinates of a cell's centre.
// Readings (of kCellPx²) that make a cell solid.
constexpr int kSolidReadings = kCellPx * kCellPx / 2;

// Seeds are local minima over (2 kSeedWindow + 1)² cells.
constexpr int kSeedWindow = 3;

constexpr float kUnreached = std::numeric_limits<float>::infinity();

inline double cellCentre(int cell_index, int image_size) {
  const int first = cell_index * kCellPx;
  const int last = std::min(first + kCellPx, image_size) - 1;
  return 0.5 * (first + last);
}

}  // namespace

int DepthSegmenter::find(int i) {
  while (parent_[static_cast<std::size_t>(i)] != i) {
    const int p = parent_[static_cast<std::size_t>(i)];
    parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(p)];
    i = p;
  }
  return i;
}

double DepthSegmenter::jump(float z, const ObservationBuilderOptions& o) const {
  return std::max(o.surface_jump_mm, o.surface_jump_fraction * static_cast<double>(z));
}

void DepthSegmenter::neighbours8(int cx, int cy, int* out) const {
  int k = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int x = cx + dx;
      const int y = cy + dy;
      out[k++] = x >= 0 && y >= 0 && x < cols_ && y < rows_ ? y * cols_ + x : -1;
    }
  }
}

Eigen::Vector3d DepthSegmenter::cellPoint(int cell, const CameraIntrinsics& /*camera*/) const {
  return cell_xyz_[static_cast<std::size_t>(cell)].cast<double>();
}

void DepthSegmenter::minFilter(const cv::Mat& src, int k, cv::Mat& row_min, cv::Mat& dst) {
  // What cv::erode(src, dst, a (2k+1)² rectangle, BORDER_REPLICATE) gives, the minimum being
  // exact whatever the order: rows, then columns. cv::erode builds its filter (and the
  // structuring element) anew on every call; this reuses the two images.
  const int rows = src.rows;
  const int cols = src.cols;
  row_min.create(rows, cols, CV_32FC1);
  dst.create(rows, cols, CV_32FC1);
  for (int y = 0; y < rows; ++y) {
    const float* s = src.ptr<float>(y);
    float* r = row_min.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      float m = s[x];
      for (int dx = -k; dx <= k; ++dx) m = std::min(m, s[std::clamp(x + dx, 0, cols - 1)]);
      r[x] = m;
    }
  }
  for (int y = 0; y < rows; ++y) {
    float* d = dst.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      float m = row_min.ptr<float>(y)[x];
      for (int dy = -k; dy <= k; ++dy) {
        m = std::min(m, row_min.ptr<float>(std::clamp(y + dy, 0, rows - 1))[x]);
      }
      d[x] = m;
    }
  }
}

double DepthSegmenter::grow(int start, double radius, const CameraIntrinsics& camera,
                            cv::Rect* cell_box) {
  // Dijkstra over the surface's cells; edges join 8-neighbours of the same surface (4-neighbours
  // would overestimate diagonal distances by up to 41 %), weighted by the 3D distance of their
  // centres. Diagonal neighbours may differ by up to two surface jumps: still one surface.
  for (const int c : reached_) dist_[static_cast<std::size_t>(c)] = kUnreached;
  reached_.clear();
  heap_.clear();
  const int* labels = cell_labels_.ptr<int>(0);
  const int surface = labels[start];
  const auto r = static_cast<float>(radius);
  auto greater = [](const std::pair<float, int>& a, const std::pair<float, int>& b) {
    return a.first > b.first;
  };
  dist_[static_cast<std::size_t>(start)] = 0.0F;
  heap_.emplace_back(0.0F, start);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), greater);
    const auto [d, c] = heap_.back();
    heap_.pop_back();
    if (d > dist_[static_cast<std::size_t>(c)]) continue;  // a stale entry
    reached_.push_back(c);
    const int cx = c % cols_;
    const int cy = c / cols_;
    const Eigen::Vector3d pc = cellPoint(c, camera);
    int next[8];
    neighbours8(cx, cy, next);
    for (const int n : next) {
      if (n < 0 || labels[n] != surface) continue;
      const float nd = d + static_cast<float>((cellPoint(n, camera) - pc).norm());
      if (nd > r || nd >= dist_[static_cast<std::size_t>(n)]) continue;
      dist_[static_cast<std::size_t>(n)] = nd;
      heap_.emplace_back(nd, n);
      std::push_heap(heap_.begin(), heap_.end(), greater);
    }
  }
  const double inv_f = 1.0 / (camera.fx * camera.fy);
  double area = 0.0;
  int x0 = cols_, y0 = rows_, x1 = -1, y1 = -1;
  for (const int c : reached_) {
    const double z = static_cast<double>(cell_z_[static_cast<std::size_t>(c)]);
    area += cell_count_[static_cast<std::size_t>(c)] * z * z * inv_f;
    const int cx = c % cols_;
    const int cy = c / cols_;
    x0 = std::min(x0, cx);
    x1 = std::max(x1, cx);
    y0 = std::min(y0, cy);
    y1 = std::max(y1, cy);
  }
  if (cell_box != nullptr) {
    *cell_box = x1 < 0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  }
  return area;
}

void DepthSegmenter::attachOccluders(int start, double radius, const CameraIntrinsics& camera,
                                     const ObservationBuilderOptions& options, cv::Rect& cell_box) {
  // Fingers in front of the palm (a fist, a grasp, the thumb across the palm) or just behind the
  // knuckles are separate surfaces when the depth jumps between them exceed the surface jump.
  // Cells of other surfaces no larger than a hand that touch the part (8-neighbours), lie at most
  // attach_behind_mm behind the cell they touch (any amount in front) and within `radius` of
  // the seed in 3D join it; breadth-first, so a finger joins through the finger next to it.
  const int* labels = cell_labels_.ptr<int>(0);
  const int surface = labels[start];
  const Eigen::Vector3d seed = cellPoint(start, camera);
  const double r2 = radius * radius;
  for (std::size_t k = 0; k < reached_.size(); ++k) {
    const int c = reached_[k];
    int next[8];
    neighbours8(c % cols_, c / cols_, next);
    for (const int n : next) {
      if (n < 0 || labels[n] < 0 || labels[n] == surface) continue;
      // Never a surface larger than a hand (a wall, a desk, the chest just behind the hand).
      if (surface_area_[static_cast<std::size_t>(labels[n])] > options.max_hand_area_mm2) continue;
      if (dist_[static_cast<std::size_t>(n)] != kUnreached) continue;  // already in
      if (static_cast<double>(cell_z_[static_cast<std::size_t>(n)] -
                              cell_z_[static_cast<std::size_t>(c)]) > options.attach_behind_mm) {
        continue;
      }
      if ((cellPoint(n, camera) - seed).squaredNorm() > r2) continue;
      dist_[static_cast<std::size_t>(n)] = dist_[static_cast<std::size_t>(c)];
      reached_.push_back(n);
      frontier_[static_cast<std::size_t>(n)] = 1;
      marked_.push_back(n);
      const int nx = n % cols_;
      const int ny = n / cols_;
      cell_box |= cv::Rect(nx, ny, 1, 1);
    }
  }
}

double DepthSegmenter::frontierLength(const CameraIntrinsics& camera) {
  // Frontier cells: reached, with a neighbour of the same surface that was not reached, or on the
  // image border (the surface may go on outside the image).
  if (frontier_.size() != cell_z_.size()) {
    frontier_.assign(cell_z_.size(), 0);
    marked_.clear();
  }
  for (const int c : marked_) frontier_[static_cast<std::size_t>(c)] = 0;
  marked_.assign(reached_.begin(), reached_.end());
  for (const int c : reached_) frontier_[static_cast<std::size_t>(c)] = 1;
  const int* labels = cell_labels_.ptr<int>(0);
  double length = 0.0;
  open_distance_ = std::numeric_limits<double>::infinity();
  for (const int c : reached_) {
    const int cx = c % cols_;
    const int cy = c / cols_;
    bool open = cx == 0 || cy == 0 || cx == cols_ - 1 || cy == rows_ - 1;
    int next[8];
    neighbours8(cx, cy, next);
    for (const int n : next) {
      if (open) break;
      open = n >= 0 && labels[n] == labels[c] && frontier_[static_cast<std::size_t>(n)] == 0;
    }
    if (open) {
      frontier_[static_cast<std::size_t>(c)] = 2;
      open_distance_ =
          std::min(open_distance_, static_cast<double>(dist_[static_cast<std::size_t>(c)]));
      length += static_cast<double>(cell_z_[static_cast<std::size_t>(c)]) * kCellPx / camera.fx;
    }
  }
  return length;
}

void DepthSegmenter::skinEvidence(const cv::Mat& depth_mm, const cv::Mat& color,
                                  const SkinDetector& skin, const SkinThresholds& thresholds,
                                  const CameraIntrinsics& camera,
                                  const ObservationBuilderOptions& options,
                                  std::int64_t& skin_pixels, std::int64_t& informative) const {
  skin_pixels = 0;
  informative = 0;
  const int w = camera.width;
  const int h = camera.height;
  for (const int cell : reached_) {
    const float zc = cell_z_[static_cast<std::size_t>(cell)];
    const auto limit = static_cast<float>(static_cast<double>(zc) + jump(zc, options));
    const int px0 = (cell % cols_) * kCellPx;
    const int py0 = (cell / cols_) * kCellPx;
    for (int y = py0; y < std::min(py0 + kCellPx, h); ++y) {
      const float* d = depth_mm.ptr<float>(y);
      const std::uint8_t* c = color.ptr<std::uint8_t>(y);
      for (int x = px0; x < std::min(px0 + kCellPx, w); ++x) {
        if (!(d[x] > 0.0F) || d[x] > limit) continue;
        const std::uint8_t* p = c + 3 * x;
        if (!colorIsInformative(p[0], p[1], p[2])) continue;
        ++informative;
        if (static_cast<double>(skin.probabilityOfBgr(p[0], p[1], p[2])) >= thresholds.high) {
          ++skin_pixels;
        }
      }
    }
  }
}

void DepthSegmenter::segment(const cv::Mat& depth_mm, const cv::Mat& color, bool use_skin,
                             const SkinDetector& skin, const SkinThresholds& thresholds,
                             const CameraIntrinsics& camera, const std::optional<HandPrior>& prior,
                             const ObservationBuilderOptions& options, cv::Mat& region_out,
                             cv::Rect& box_out, SurfaceChoice& choice) {
  choice = SurfaceChoice();
  const int w = camera.width;
  const int h = camera.height;
  region_out.create(h, w, CV_8UC1);
  zeroImage(region_out);
  box_out = cv::Rect();

  // 1. Cells: nearest reading and number of readings.
  cols_ = (w + kCellPx - 1) / kCellPx;
  rows_ = (h + kCellPx - 1) / kCellPx;
  const std::size_t cells = static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_);
  cell_z_.assign(cells, std::numeric_limits<float>::infinity());
  cell_count_.assign(cells, 0);
  // The lists below hold at most one entry per cell (the heap: stale entries aside, which stay
  // far fewer): reserved for the image size, so that a frame with more surfaces or a larger
  // region than any before does not allocate in the middle of a run.
  if (reached_.capacity() < cells) {
    reached_.reserve(cells);
    marked_.reserve(cells);
    heap_.reserve(cells);
    surface_cells_.reserve(cells);
    surface_area_.reserve(cells);
    order_.reserve(cells);
  }
  for (int y = 0; y < h; ++y) {
    const float* d = depth_mm.ptr<float>(y);
    float* cz = cell_z_.data() + static_cast<std::size_t>(y / kCellPx) * cols_;
    std::uint16_t* cc = cell_count_.data() + static_cast<std::size_t>(y / kCellPx) * cols_;
    for (int x = 0; x < w; ++x) {
      const float z = d[x];
      if (z > 0.0F) {
        const int c = x / kCellPx;
        cz[c] = std::min(cz[c], z);
        ++cc[c];
      }
    }
  }
  for (std::size_t i = 0; i < cells; ++i) {
    if (cell_count_[i] == 0) cell_z_[i] = 0.0F;
  }
  // Each cell's centre in 3D, once: the growth visits every cell up to eight times.
  cell_xyz_.resize(cells);
  for (std::size_t i = 0; i < cells; ++i) {
    const int cx = static_cast<int>(i % static_cast<std::size_t>(cols_));
    const int cy = static_cast<int>(i / static_cast<std::size_t>(cols_));
    cell_xyz_[i] = camera
                       .backProject(cellCentre(cx, camera.width), cellCentre(cy, camera.height),
                                    static_cast<double>(cell_z_[i]))
                       .cast<float>();
  }

  // 2. Surfaces: union-find over 4-neighbouring cells within the surface jump.
  parent_.resize(cells);
  std::iota(parent_.begin(), parent_.end(), 0);
  for (int cy = 0; cy < rows_; ++cy) {
    for (int cx = 0; cx < cols_; ++cx) {
      const int i = cy * cols_ + cx;
      const float z = cell_z_[static_cast<std::size_t>(i)];
      if (z <= 0.0F) continue;
      const int neighbours[2] = {cx + 1 < cols_ ? i + 1 : -1, cy + 1 < rows_ ? i + cols_ : -1};
      for (const int j : neighbours) {
        if (j < 0) continue;
        const float zj = cell_z_[static_cast<std::size_t>(j)];
        if (zj <= 0.0F) continue;
        if (static_cast<double>(std::abs(z - zj)) > jump(std::min(z, zj), options)) continue;
        const int a = find(i);
        const int b = find(j);
        if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  // Compact labels; per surface: cells, nearest cell, member lists.
  label_of_root_.assign(cells, -1);
  cell_labels_.create(rows_, cols_, CV_32SC1);
  surface_cells_.clear();
  surface_area_.clear();
  const double inv_f = 1.0 / (camera.fx * camera.fy);
  int* labels = cell_labels_.ptr<int>(0);
  for (std::size_t i = 0; i < cells; ++i) {
    if (cell_z_[i] <= 0.0F) {
      labels[i] = -1;
      continue;
    }
    const int root = find(static_cast<int>(i));
    int& label = label_of_root_[static_cast<std::size_t>(root)];
    if (label < 0) {
      label = static_cast<int>(surface_cells_.size());
      surface_cells_.push_back(0);
      surface_area_.push_back(0.0);
    }
    labels[i] = label;
    ++surface_cells_[static_cast<std::size_t>(label)];
    const double z = static_cast<double>(cell_z_[i]);
    surface_area_[static_cast<std::size_t>(label)] += cell_count_[i] * z * z * inv_f;
  }
  const std::size_t surfaces = surface_cells_.size();
  for (std::size_t s = 0; s < surfaces; ++s) {
    if (surface_cells_[s] >= options.min_surface_cells) ++choice.surfaces;
  }

  // 3. Selection: a start cell and a geodesic radius.
  if (dist_.size() != cells) {  // a new image size: no index of the last frame is valid
    dist_.assign(cells, kUnreached);
    reached_.clear();
    frontier_.assign(cells, 0);
    marked_.clear();
  }
  int start = -1;
  double radius = 0.0;
  cv::Rect cell_box;
  auto big_enough = [&](int label) {
    return label >= 0 &&
           surface_cells_[static_cast<std::size_t>(label)] >= options.min_surface_cells;
  };
  if (prior) {
    double best = std::numeric_limits<double>::infinity();
    int best_cell = -1;
    for (std::size_t i = 0; i < cells; ++i) {
      if (!big_enough(labels[i])) continue;
      const double d = (cellPoint(static_cast<int>(i), camera) - prior->position_mm).squaredNorm();
      if (d < best) {
        best = d;
        best_cell = static_cast<int>(i);
      }
    }
    if (best_cell >= 0 && std::sqrt(best) <= options.prior_gate_mm) {
      start = best_cell;
      radius = options.hand_radius_mm + std::sqrt(best);
      choice.from_prior = true;
      choice.area_mm2 = grow(start, radius, camera, &cell_box);
    }
  }
  if (start < 0) {
    // Seeds: solid cells that are the nearest solid cell within kSeedWindow cells around them
    // (local depth minima: a hand held up is one), nearest first.
    seed_z_.create(rows_, cols_, CV_32FC1);
    for (std::size_t i = 0; i < cells; ++i) {
      seed_z_.ptr<float>(0)[i] = big_enough(labels[i]) && cell_count_[i] >= kSolidReadings
                                     ? cell_z_[i]
                                     : std::numeric_limits<float>::max();
    }
    minFilter(seed_z_, kSeedWindow, seed_row_min_, seed_min_);
    order_.clear();
    for (std::size_t i = 0; i < cells; ++i) {
      const float z = seed_z_.ptr<float>(0)[i];
      if (z < std::numeric_limits<float>::max() && z <= seed_min_.ptr<float>(0)[i]) {
        order_.push_back(static_cast<int>(i));
      }
    }
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      return cell_z_[static_cast<std::size_t>(a)] < cell_z_[static_cast<std::size_t>(b)];
    });
    covered_.assign(cells, 0);
    // A hand longer than the default's reaches further from its nearest reading: the radius
    // grows with hand_length_mm (never shrinks), or a large hand seen fingertip first is cut
    // short at the radius, and the shape-based wrist cut takes that edge for a forearm
    // (docs/observation.md, "Choosing").
    // The length search_radius_mm is meant for: the options' own default (the default hand's).
    static const double default_length = ObservationBuilderOptions().hand_length_mm;
    radius = options.search_radius_mm * std::max(1.0, options.hand_length_mm / default_length);
    const bool weigh_skin = use_skin && !color.empty();
    choice.skin_checked = weigh_skin;
    // Grow the seeds nearest first; each grown part covers its cells (no seed there again).
    // Candidates are ranked: skin seen (combined) first, then fully in view (the seed at least
    // 2 × min_seed_depth_mm from any frontier: the surface does not leave the image or go on
    // close to it), then nearest.
    int best_seed = -1;
    int best_rank = -1;
    double best_fraction = -1.0;
    int grown = 0;
    float first_candidate_z = 0.0F;
    for (const int seed : order_) {
      if (covered_[static_cast<std::size_t>(seed)] != 0) continue;
      if (grown++ >= options.max_seeds) break;
      // Past the first candidate, only seeds within skin_search_depth_mm behind it: a skin
      // candidate further back (a wall, a table) would not be the hand held up to the camera.
      if (best_seed >= 0 && static_cast<double>(cell_z_[static_cast<std::size_t>(seed)] -
                                                first_candidate_z) > options.skin_search_depth_mm) {
        break;
      }
      const double area = grow(seed, radius, camera, nullptr);
      for (const int c : reached_) covered_[static_cast<std::size_t>(c)] = 1;
      // A hand (with a little forearm) is an extremity of its surface: the surface goes on
      // beyond the grown part only through the forearm, so that frontier is short, and the
      // seed lies well inside; a chunk of a torso or a wall is cut out of a surface that goes
      // on all around it, and a body cut off by the image border starts at the border.
      const double frontier = frontierLength(camera);
      if (area < options.min_hand_area_mm2 || area > options.max_hand_area_mm2 ||
          frontier > options.max_frontier_mm || open_distance_ < options.min_seed_depth_mm) {
        continue;
      }
      ++choice.candidates;
      if (best_seed < 0) first_candidate_z = cell_z_[static_cast<std::size_t>(seed)];
      int rank = open_distance_ >= 2.0 * options.min_seed_depth_mm ? 1 : 0;
      double fraction = -1.0;
      if (weigh_skin && choice.candidates <= options.max_skin_candidates) {
        std::int64_t skin_px = 0, informative = 0;
        skinEvidence(depth_mm, color, skin, thresholds, camera, options, skin_px, informative);
        fraction =
            informative > 0 ? static_cast<double>(skin_px) / static_cast<double>(informative) : 0.0;
        if (informative >= options.min_skin_pixels && fraction >= options.min_skin_fraction) {
          rank += 2;
        }
      }
      if (rank > best_rank) {
        best_rank = rank;
        best_seed = seed;
        best_fraction = fraction;
      }
      if (best_rank == (weigh_skin ? 3 : 1)) break;  // nothing further can rank higher
      // Skin is weighed for the nearest max_skin_candidates candidates only: past them, the
      // next ones rank at most 1 (fully in view), and nearer ones of equal rank win.
      if (weigh_skin && choice.candidates >= options.max_skin_candidates && best_rank >= 1) {
        break;
      }
    }
    if (best_seed >= 0) {
      start = best_seed;
      choice.area_mm2 = grow(start, radius, camera, &cell_box);
      choice.skin_seen = best_rank >= 2;
      choice.skin_fraction = best_fraction;
    }
  }
  if (start < 0 || cell_box.empty()) return;
  choice.found = true;
  choice.centre = cellPoint(start, camera);
  choice.radius_mm = radius;
  // The frontier is the grown part's own (where its surface goes on: the forearm's end); cells
  // attached to it next are inside the hand by construction.
  frontierLength(camera);
  attachOccluders(start, radius, camera, options, cell_box);

  // 4. Region at full resolution: the readings of the reached cells near their cell's depth.
  const int x_begin = cell_box.x * kCellPx;
  const int y_begin = cell_box.y * kCellPx;
  const int x_end = std::min(w, (cell_box.x + cell_box.width) * kCellPx);
  const int y_end = std::min(h, (cell_box.y + cell_box.height) * kCellPx);
  int bx0 = w, by0 = h, bx1 = -1, by1 = -1;
  for (int y = y_begin; y < y_end; ++y) {
    const float* d = depth_mm.ptr<float>(y);
    const std::size_t cell_row = static_cast<std::size_t>(y / kCellPx) * cols_;
    const float* cz = cell_z_.data() + cell_row;
    const std::uint8_t* fr = frontier_.data() + cell_row;
    std::uint8_t* out = region_out.ptr<std::uint8_t>(y);
    for (int x = x_begin; x < x_end; ++x) {
      const float z = d[x];
      const int c = x / kCellPx;
      if (!(z > 0.0F) || fr[c] == 0) continue;
      // Behind its cell's nearest reading by at most what joins the hand: the palm behind a
      // finger in one cell stays, the background beyond the hand's edge goes.
      if (static_cast<double>(z) >
          static_cast<double>(cz[c]) + std::max(jump(cz[c], options), options.attach_behind_mm)) {
        continue;
      }
      out[x] = fr[c];
      bx0 = std::min(bx0, x);
      bx1 = std::max(bx1, x);
      by0 = std::min(by0, y);
      by1 = std::max(by1, y);
    }
  }
  if (bx1 < 0) {
    choice.found = false;
    return;
  }
  box_out = cv::Rect(bx0, by0, bx1 - bx0 + 1, by1 - by0 + 1);
}

}  // namespace handtrack::detail
