#include "reproduce_plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "plot.hpp"

namespace reproduce_plots {

namespace {

using plot::colour;
using plot::Dash;
using plot::LegendEntry;
using plot::Marker;

std::string g(double v) { return plot::tickText(v); }

std::string joined(const std::set<int>& values) {
  std::string s;
  for (int v : values) s += (s.empty() ? "" : "/") + std::to_string(v);
  return s;
}

/// "median over R repetition(s) of a F-frame sequence[, P particles x G generations]"
std::string subtitle(const std::vector<PaperCell>& cells, bool budget) {
  std::set<int> reps, frames;
  for (const PaperCell& c : cells) {
    reps.insert(c.repetitions);
    frames.insert(c.frames);
  }
  std::string s =
      "median over " + joined(reps) + " repetition(s) of a " + joined(frames) + "-frame sequence";
  if (budget) {
    s += ", " + std::to_string(cells.front().particles) + " particles x " +
         std::to_string(cells.front().generations) + " generations";
  }
  return s;
}

/// A line of medians with min..max error bars.
void medianLine(plot::Panel& p, const std::vector<const PaperCell*>& cells,
                const std::vector<double>& xs, const cv::Scalar& c, const std::string& label,
                Marker marker = Marker::kCircle, bool join = true) {
  std::vector<double> med, lo, hi;
  for (const PaperCell* cell : cells) {
    med.push_back(cell->median);
    lo.push_back(cell->min);
    hi.push_back(cell->max);
  }
  p.errorBars(xs, lo, hi, c);
  if (join) {
    p.line(xs, med, c, label, marker);
  } else {
    p.markers(xs, med, c, marker, label);
  }
}

double maxOf(const std::vector<PaperCell>& cells) {
  double m = 0.0;
  for (const PaperCell& c : cells) m = std::max(m, c.max);
  return m;
}

void budget(const std::vector<PaperCell>& cells, plot::Figure& fig) {
  plot::Panel& p = fig.addPanel();
  std::set<int> particles;
  for (const PaperCell& c : cells) particles.insert(c.particles);
  int k = 0;
  for (int n : particles) {
    std::vector<const PaperCell*> mine;
    for (const PaperCell& c : cells)
      if (c.particles == n) mine.push_back(&c);
    std::sort(mine.begin(), mine.end(), [](const PaperCell* a, const PaperCell* b) {
      return a->generations < b->generations;
    });
    std::vector<double> xs;
    for (const PaperCell* c : mine) xs.push_back(c->generations);
    medianLine(p, mine, xs, colour(k++), std::to_string(n) + " particles");
  }
  p.markers({25.0}, {5.0}, plot::kGrey, Marker::kCross, "paper: ~5 mm at 64 x 25");
  fig.title =
      "Error vs PSO budget (cf. paper Fig. 2a)\n" + subtitle(cells, false) + ", 500 mm, no noise";
  p.x.label = "PSO generations";
  p.y.label = "median error Delta (mm)";
  p.autoRange();
}

void distance(const std::vector<PaperCell>& cells, plot::Figure& fig) {
  plot::Panel& p = fig.addPanel();
  std::vector<const PaperCell*> mine;
  for (const PaperCell& c : cells) mine.push_back(&c);
  std::sort(mine.begin(), mine.end(),
            [](const PaperCell* a, const PaperCell* b) { return a->distance_mm < b->distance_mm; });
  std::vector<double> xs;
  for (const PaperCell* c : mine) xs.push_back(c->distance_mm);
  medianLine(
      p, mine, xs, colour(0),
      "median, " + std::to_string(cells.front().repetitions) + " repetition(s) (bars: min..max)");
  p.hline(7.5, plot::kGrey, Dash::kDashed);
  p.addLegend({"paper: at most 7.5 mm", plot::kGrey, LegendEntry::Kind::kLine, Marker::kNone,
               Dash::kDashed});
  p.markers({500.0, 2500.0}, {5.0, 7.5}, plot::kGrey, Marker::kCross,
            "paper: 5 mm at 0.5 m, <= 7.5 mm at 2.5 m");
  fig.title = "Error vs distance (cf. paper Fig. 2b)\n" + subtitle(cells, true);
  p.x.label = "mean distance of the hand from the camera (mm)";
  p.y.label = "median error Delta (mm)";
  p.legend_place = plot::LegendPlace::kLowerRight;
  p.autoRange();
  p.y.range(0.0, std::max(8.5, 1.15 * maxOf(cells)));
}

void noise(const std::vector<PaperCell>& cells, plot::Figure& fig) {
  const int reps = cells.front().repetitions;
  const double top = std::max(26.0, 1.45 * maxOf(cells));  // room for the legend above the data
  struct Sweep {
    bool depth;
    const char* xlabel;
    const char* other;
    const char* title;
  };
  for (const Sweep& s : {Sweep{true, "sigma of the Gaussian depth noise (mm)", "no skin noise",
                               "Error vs depth noise"},
                         Sweep{false, "pixels with a flipped skin label (% of the image)",
                               "no depth noise", "Error vs skin-label noise"}}) {
    plot::Panel& p = fig.addPanel();
    auto xOf = [&](const PaperCell& c) {
      return s.depth ? c.depth_noise_mm : 100.0 * c.skin_flip_fraction;
    };
    std::vector<const PaperCell*> mine;
    for (const PaperCell& c : cells) {
      if ((s.depth ? c.skin_flip_fraction : c.depth_noise_mm) == 0.0) mine.push_back(&c);
    }
    std::sort(mine.begin(), mine.end(),
              [&](const PaperCell* a, const PaperCell* b) { return xOf(*a) < xOf(*b); });
    p.hband(5.0, 25.0, plot::kGrey, 0.15);
    p.addLegend(
        {"paper: 5-25 mm under heavy noise", cv::Scalar(222, 222, 222), LegendEntry::Kind::kBox});
    if (!mine.empty()) {
      std::vector<double> xs;
      for (const PaperCell* c : mine) xs.push_back(xOf(*c));
      medianLine(p, mine, xs, colour(0),
                 std::string(s.other) + ", " + std::to_string(reps) + " repetition(s)");
    }
    for (const PaperCell& c : cells) {
      if (c.depth_noise_mm > 0.0 && c.skin_flip_fraction > 0.0) {
        medianLine(p, {&c}, {xOf(c)}, colour(3),
                   "both: sigma " + g(c.depth_noise_mm) + " mm and " +
                       g(100.0 * c.skin_flip_fraction) + " % flipped",
                   Marker::kSquare, false);
      }
    }
    p.title = s.title;
    p.x.label = s.xlabel;
    p.y.label = "median error Delta (mm)";
    p.legend_place = plot::LegendPlace::kUpperLeft;
    p.autoRange();
    p.y.range(0.0, top);  // shared by both panels
  }
  fig.title =
      "Error vs observation noise (cf. paper Fig. 2c): " + subtitle(cells, true) + ", 500 mm";
}

void viewpoint(const std::vector<PaperCell>& cells, plot::Figure& fig) {
  plot::Panel& p = fig.addPanel();
  std::vector<const PaperCell*> mine;
  for (const PaperCell& c : cells) mine.push_back(&c);
  std::sort(mine.begin(), mine.end(),
            [](const PaperCell* a, const PaperCell* b) { return a->viewpoint < b->viewpoint; });
  std::vector<double> xs, lo, hi;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const PaperCell& c = *mine[k];
    const double x = static_cast<double>(k);
    p.rect(x - 0.4, 0.0, x + 0.4, c.median, colour(0));
    xs.push_back(x);
    lo.push_back(c.min);
    hi.push_back(c.max);
    p.x.ticks.emplace_back(x, std::to_string(c.viewpoint) + "\naz " + g(c.azimuth_deg) +
                                  " deg\nel " + g(c.elevation_deg) + " deg");
  }
  p.errorBars(xs, lo, hi, cv::Scalar(0, 0, 0));
  p.addLegend(
      {"median, " + std::to_string(cells.front().repetitions) + " repetition(s) (bars: min..max)",
       colour(0), LegendEntry::Kind::kBox});
  fig.title = "Error vs viewpoint (cf. paper Fig. 2d)\n" + subtitle(cells, true);
  p.x.label = "camera placement on the hemisphere (SequenceOptions::paperViewpoints)";
  p.y.label = "median error Delta (mm)";
  p.x.grid = false;
  p.legend_place = plot::LegendPlace::kUpperCenter;
  p.x.range(-0.6, static_cast<double>(mine.size()) - 0.4);
  p.y.range(0.0, 1.3 * maxOf(cells));
}

}  // namespace

void paper(const std::string& experiment, const std::vector<PaperCell>& cells,
           const std::string& png) {
  if (cells.empty()) throw std::runtime_error("no cells to plot");
  if (experiment == "noise") {
    plot::Figure fig(1240, 560);
    noise(cells, fig);
    fig.save(png);
    return;
  }
  plot::Figure fig(880, 600);
  if (experiment == "budget") {
    budget(cells, fig);
  } else if (experiment == "distance") {
    distance(cells, fig);
  } else if (experiment == "viewpoint") {
    viewpoint(cells, fig);
  } else {
    throw std::runtime_error("no plot for the experiment '" + experiment + "'");
  }
  fig.save(png);
}

void init(const std::vector<double>& fractions, double bin_mm, const std::string& png) {
  plot::Figure fig(880, 560);
  plot::Panel& p = fig.addPanel();
  double within = 0.0;
  for (std::size_t b = 0; b < fractions.size(); ++b) {
    const double start = static_cast<double>(b) * bin_mm;
    if (start + bin_mm <= 40.0 + 1e-9) within += fractions[b];
    p.rect(start + 0.05 * bin_mm, 0.0, start + 0.95 * bin_mm, fractions[b], colour(0));
  }
  char pct[32];
  std::snprintf(pct, sizeof pct, "%.1f", 100.0 * within);
  p.addLegend({std::string("libhandtrack: ") + pct + " % within 40 mm", colour(0),
               LegendEntry::Kind::kBox});
  p.vline(40.0, colour(3), Dash::kDashed, 2);
  p.addLegend({"40 mm (paper: 74 % within)", colour(3), LegendEntry::Kind::kLine, Marker::kNone,
               Dash::kDashed});
  fig.title = "Single-frame pose estimation from no prior (cf. paper Fig. 4)";
  p.x.label = "mean keypoint error of the estimate (mm; last bar: 200 mm and beyond)";
  p.y.label = "fraction of estimates";
  p.autoRange();
  p.x.range(0.0, static_cast<double>(fractions.size()) * bin_mm);
  fig.save(png);
}

void scene(const std::vector<SceneCell>& cells, int frames, int repetitions, int particles,
           int generations, const std::string& png) {
  if (cells.empty()) throw std::runtime_error("no cells to plot");
  struct Series {
    const char* key;
    const char* label;
    int colour;
  };
  const Series series[] = {{"colour_depth", "colour + depth (combined)", 0},
                           {"depth_only", "depth only", 1},
                           {"skin", "skin (paper)", 2}};
  auto nameOf = [](const SceneCell& c) {
    return c.series == "skin" ? c.row + ", skin (paper)" : c.row;
  };
  std::vector<std::string> rows;
  std::vector<double> distances;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const SceneCell& c : cells) {
    if (std::find(rows.begin(), rows.end(), nameOf(c)) == rows.end()) rows.push_back(nameOf(c));
    if (std::find(distances.begin(), distances.end(), c.distance_mm) == distances.end())
      distances.push_back(c.distance_mm);
    for (double v : {c.median, c.p90}) {
      if (std::isfinite(v) && v > 0.0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  std::sort(distances.begin(), distances.end());
  if (!std::isfinite(lo)) {
    lo = 1.0;
    hi = 10.0;
  }
  lo = std::min(lo, 8.0) / 1.3;
  hi = std::max(hi, 10.0) * 3.0;  // room for the labels right of the bars

  const int n = static_cast<int>(distances.size());
  plot::Figure fig(430 * n + 220, 30 * static_cast<int>(rows.size()) + 250);
  constexpr double kHeight = 0.38;
  for (int k = 0; k < n; ++k) {
    const double d = distances[static_cast<std::size_t>(k)];
    plot::Panel& p = fig.addPanel();
    for (std::size_t s = 0; s < 3; ++s) {
      const Series& se = series[s];
      std::vector<double> ys, meds, p90s;
      for (const SceneCell& c : cells) {
        if (c.distance_mm != d || c.series != se.key) continue;
        const auto index = std::find(rows.begin(), rows.end(), nameOf(c)) - rows.begin();
        const double offset = c.series == "skin" ? 0.0 : (static_cast<double>(s) - 0.5) * kHeight;
        const double y = static_cast<double>(index) + offset;
        if (!std::isfinite(c.median)) continue;
        const double p90 = std::isfinite(c.p90) ? c.p90 : c.median;
        p.rect(lo, y - kHeight / 2, c.median, y + kHeight / 2, colour(se.colour));
        ys.push_back(y);
        meds.push_back(c.median);
        p90s.push_back(std::max(p90, c.median));
        if (c.series != "depth_only") {  // one label per row pair
          char note[32];
          std::snprintf(note, sizeof note, "%.0f/%.0f%%", c.found_pct, c.tracking_pct);
          p.text(std::max(c.median, p90) * 1.15,
                 y + (c.series == "colour_depth" ? 0.5 * kHeight : 0.0), note, plot::kDarkGrey,
                 0.33);
        }
      }
      p.errorBarsX(ys, meds, p90s, cv::Scalar(0, 0, 0));
    }
    p.vline(8.0, colour(0), Dash::kDashed);
    p.vline(10.0, colour(1), Dash::kDotted);
    p.title = "hand at " + plot::tickText(d) + " mm";
    p.x.label = "median Delta (mm; whisker: p90)";
    p.x.log = true;
    p.x.range(lo, hi);
    p.y.inverted = true;
    p.y.grid = false;
    p.y.range(-0.6, static_cast<double>(rows.size()) - 0.4);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      std::string label = k == 0 ? rows[r] : "";
      std::replace(label.begin(), label.end(), '_', ' ');
      p.y.ticks.emplace_back(static_cast<double>(r), label);
    }
    p.legend_place = plot::LegendPlace::kNone;
  }
  for (const Series& se : series)
    fig.legend.push_back({se.label, colour(se.colour), LegendEntry::Kind::kBox});
  fig.legend.push_back({"goal colour + depth: 8 mm", colour(0), LegendEntry::Kind::kLine,
                        Marker::kNone, Dash::kDashed});
  fig.legend.push_back({"goal depth only: 10 mm", colour(1), LegendEntry::Kind::kLine,
                        Marker::kNone, Dash::kDotted});
  fig.title = "Realistic synthetic scenes: " + std::to_string(frames) + " frames x " +
              std::to_string(repetitions) + " repetition(s), " + std::to_string(particles) + " x " +
              std::to_string(generations) +
              "\nlabels: % frames with a hand found / % in state tracking";
  fig.save(png);
}

void shape(const std::vector<ShapeCase>& cases, int frames, int runs, const std::string& png) {
  if (cases.empty()) throw std::runtime_error("no cases to plot");
  plot::Figure fig(std::max(900, 110 * static_cast<int>(cases.size()) + 200), 540);
  plot::Panel& p = fig.addPanel();
  constexpr double kWidth = 0.27;
  const char* models[] = {"default", "calibrated", "true"};
  for (int m = 0; m < 3; ++m) {
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const ShapeCase& c = cases[i];
      const double v = m == 0 ? c.default_mm : (m == 1 ? c.calibrated_mm : c.true_mm);
      const double x = static_cast<double>(i) + (m - 1) * kWidth;
      p.rect(x - kWidth / 2, 0.0, x + kWidth / 2, v, colour(m));
    }
    p.addLegend({models[m], colour(m), LegendEntry::Kind::kBox});
  }
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::string label = cases[i].key;  // "scale0.8+all": the scene on a second line
    const auto plus = label.find('+');
    if (plus != std::string::npos) label.insert(plus, "\n");
    p.x.ticks.emplace_back(static_cast<double>(i), label);
  }
  fig.title =
      "Hands of other shapes tracked with the default, the calibrated and the true model\n" +
      std::to_string(frames) + "-frame sequence, 64 x 25, median of " + std::to_string(runs) +
      " run(s), errors across models (21 keypoints)";
  p.x.label = "hand";
  p.y.label = "mean keypoint error (mm)";
  p.x.grid = false;
  p.autoRange();
  p.x.range(-0.6, static_cast<double>(cases.size()) - 0.4);
  p.y.range(0.0, p.y.hi * 1.2);  // room for the legend
  fig.save(png);
}

}  // namespace reproduce_plots
