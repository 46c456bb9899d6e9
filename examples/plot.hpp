// A small chart drawer for the examples' PNG plots, in-process with OpenCV (cv::line,
// cv::putText): axes with ticks and tick labels, axis labels, titles, grid, legends; lines with
// markers, error bars, rectangles (bars, bands), reference lines and text, all in data
// coordinates. No interpreter, no other library: handtrack_reproduce draws its figures with it.
//
//   plot::Figure fig(900, 560);
//   fig.title = "Error vs distance";
//   plot::Panel& p = fig.addPanel();
//   p.x.label = "distance (mm)";
//   p.y.label = "median error (mm)";
//   p.line({500, 1000}, {5.1, 5.9}, plot::colour(0), "median", plot::Marker::kCircle);
//   fig.save("distance.png");  // throws std::runtime_error when it cannot
//
// Text is drawn with OpenCV's Hershey font: ASCII only (write "Delta", "sigma", "deg").
#pragma once

#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace plot {

/// matplotlib's default colour cycle ("C0".."C9", tab10), as BGR.
cv::Scalar colour(int k);
inline const cv::Scalar kGrey(128, 128, 128);
inline const cv::Scalar kDarkGrey(90, 90, 90);

enum class Marker { kNone, kCircle, kSquare, kCross };
enum class Dash { kSolid, kDashed, kDotted };

/// One axis of a panel: its range, scale, ticks and label.
struct Axis {
  std::string label;
  double lo = 0.0, hi = 1.0;            ///< the range drawn (see Panel::autoRange)
  bool log = false;                     ///< logarithmic scale (lo must be > 0)
  bool inverted = false;                ///< y only: lo at the top (rows of a horizontal bar chart)
  bool auto_lo = true, auto_hi = true;  ///< autoRange may change lo / hi
  /// Tick positions and labels; empty: chosen from the range (1-2-5 steps, or decades).
  std::vector<std::pair<double, std::string>> ticks;
  bool grid = true;

  /// Fixes the range (no autoRange).
  void range(double from, double to) {
    lo = from;
    hi = to;
    auto_lo = auto_hi = false;
  }
};

/// A legend entry: a sample of the element and its label.
struct LegendEntry {
  std::string label;
  cv::Scalar colour;
  enum class Kind { kLine, kBox, kMarker } kind = Kind::kLine;
  Marker marker = Marker::kNone;
  Dash dash = Dash::kSolid;
};

enum class LegendPlace { kNone, kUpperLeft, kUpperRight, kLowerRight, kLowerLeft, kUpperCenter };

/// One chart: axes and the elements drawn in its data coordinates.
class Panel {
 public:
  Axis x, y;
  std::string title;
  LegendPlace legend_place = LegendPlace::kUpperRight;
  std::vector<LegendEntry> legend;

  /// A polyline through the points, with a marker on each (a legend entry if `label` is set).
  void line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& c,
            const std::string& label = "", Marker marker = Marker::kNone, Dash dash = Dash::kSolid,
            int thickness = 2);
  /// Markers only.
  void markers(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& c,
               Marker marker, const std::string& label = "");
  /// Vertical error bars from lo[i] to hi[i] at xs[i], with caps.
  void errorBars(const std::vector<double>& xs, const std::vector<double>& lo,
                 const std::vector<double>& hi, const cv::Scalar& c);
  /// Horizontal error bars from lo[i] to hi[i] at ys[i], with caps.
  void errorBarsX(const std::vector<double>& ys, const std::vector<double>& lo,
                  const std::vector<double>& hi, const cv::Scalar& c);
  /// A filled rectangle (a bar, a band), `alpha` < 1 for a translucent one.
  void rect(double x0, double y0, double x1, double y1, const cv::Scalar& c, double alpha = 1.0);
  /// Lines across the whole panel.
  void hline(double yv, const cv::Scalar& c, Dash dash = Dash::kDashed, int thickness = 1);
  void vline(double xv, const cv::Scalar& c, Dash dash = Dash::kDashed, int thickness = 1);
  /// A band across the whole panel between y0 and y1.
  void hband(double y0, double y1, const cv::Scalar& c, double alpha);
  /// Text whose left end is at (xv, yv), centred vertically.
  void text(double xv, double yv, const std::string& s, const cv::Scalar& c, double scale = 0.35);
  /// A legend entry without an element (for elements drawn with rect, hline, ...).
  void addLegend(LegendEntry e) { legend.push_back(std::move(e)); }

  /// Sets the automatic ends of the axes from the data (with a margin; 0 kept in view when
  /// the data are all positive and `y_from_zero`).
  void autoRange(bool y_from_zero = true);

  /// Draws the panel into `area` (a part of the figure's canvas).
  void render(cv::Mat& canvas, const cv::Rect& area) const;

 private:
  struct Mapping;
  using Op = std::function<void(cv::Mat&, const Mapping&)>;
  std::vector<Op> ops_;
  std::vector<double> data_x_, data_y_;  // for autoRange
  void note(const std::vector<double>& xs, const std::vector<double>& ys);
};

/// A canvas with a title, panels side by side and an optional legend along the bottom.
class Figure {
 public:
  Figure(int width, int height) : width_(width), height_(height) {}
  std::string title;                ///< lines separated by '\n'
  std::vector<LegendEntry> legend;  ///< the figure's own legend, under the panels
  Panel& addPanel() {
    panels_.emplace_back();
    return panels_.back();
  }
  std::deque<Panel>& panels() { return panels_; }
  cv::Mat render() const;
  /// Renders and writes a PNG; throws std::runtime_error when it cannot.
  void save(const std::string& path) const;

 private:
  int width_, height_;
  std::deque<Panel> panels_;  // addPanel's references stay valid
};

/// "%g"-like text of a tick value ("0.5", "20", "1e+03" avoided: "1000").
std::string tickText(double v);

}  // namespace plot
