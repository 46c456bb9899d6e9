// handtrack_reproduce's figures (DIR/<experiment>.png), drawn in-process with plot.hpp from the
// figures the program also writes to its summary CSVs. Each function throws
// std::runtime_error when it cannot write the PNG.
#pragma once

#include <string>
#include <vector>

namespace reproduce_plots {

/// One cell of a Fig. 2 experiment: a row of DIR/<experiment>_summary.csv.
struct PaperCell {
  std::string key;
  std::string series;  ///< noise: "none", "depth", "skin" or "both"
  int particles = 0, generations = 0, repetitions = 0, frames = 0;
  int viewpoint = -1;
  double distance_mm = 0.0, depth_noise_mm = 0.0, skin_flip_fraction = 0.0;
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  double median = 0.0, min = 0.0, max = 0.0;  ///< Δ over the repetitions, mm
};

/// budget (Fig. 2a), distance (2b), noise (2c, two panels) or viewpoint (2d).
void paper(const std::string& experiment, const std::vector<PaperCell>& cells,
           const std::string& png);

/// Fig. 4: the histogram of single-frame errors; `fractions[b]` covers [b, b + 1) × bin_mm,
/// the last bin everything beyond.
void init(const std::vector<double>& fractions, double bin_mm, const std::string& png);

/// One cell of the scene experiment at one distance: a row of DIR/scene_summary.csv.
struct SceneCell {
  std::string row;     ///< "hand_only", ..., "all"
  std::string series;  ///< "colour_depth", "depth_only" or "skin"
  double distance_mm = 0.0;
  double median = 0.0, p90 = 0.0;  ///< Δ over the visible frames, mm (NaN: none)
  double found_pct = 0.0, tracking_pct = 0.0;
};

void scene(const std::vector<SceneCell>& cells, int frames, int repetitions, int particles,
           int generations, const std::string& png);

/// One case of the shape experiment: the median run's mean keypoint error with each model.
struct ShapeCase {
  std::string key;  ///< "scale0.8", "variant1+all", ...
  double default_mm = 0.0, calibrated_mm = 0.0, true_mm = 0.0;
};

void shape(const std::vector<ShapeCase>& cases, int frames, int runs, const std::string& png);

}  // namespace reproduce_plots
