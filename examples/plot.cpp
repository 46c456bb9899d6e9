#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace plot {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.42;
constexpr double kLabelScale = 0.48;
constexpr double kTitleScale = 0.52;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kGridColour(225, 225, 225);

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::string line;
  std::istringstream in(s);
  while (std::getline(in, line)) out.push_back(line);
  if (out.empty()) out.emplace_back();
  return out;
}

cv::Size textSize(const std::string& s, double scale, int* baseline = nullptr) {
  int b = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &b);
  if (baseline != nullptr) *baseline = b;
  return size;
}

int lineHeight(double scale) { return textSize("Ag", scale).height + 7; }

/// Text with its left end at x and its baseline at y.
void put(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& c) {
  cv::putText(img, s, at, kFont, scale, c, 1, cv::LINE_AA);
}

/// Text centred horizontally on cx, its top at `top`; several lines go downwards.
void putCentred(cv::Mat& img, const std::string& s, int cx, int top, double scale,
                const cv::Scalar& c) {
  const int h = lineHeight(scale);
  int y = top;
  for (const std::string& l : lines(s)) {
    const cv::Size size = textSize(l, scale);
    put(img, l, {cx - size.width / 2, y + size.height}, scale, c);
    y += h;
  }
}

/// Text turned a quarter to the left, centred on (cx, cy).
void putVertical(cv::Mat& img, const std::string& s, int cx, int cy, double scale,
                 const cv::Scalar& c) {
  int base = 0;
  const cv::Size size = textSize(s, scale, &base);
  cv::Mat flat(size.height + base + 4, size.width + 4, img.type(), kWhite);
  put(flat, s, {2, size.height + 2}, scale, c);
  cv::Mat turned;
  cv::rotate(flat, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect to(cx - turned.cols / 2, cy - turned.rows / 2, turned.cols, turned.rows);
  to &= cv::Rect(0, 0, img.cols, img.rows);
  if (to.area() == 0) return;
  cv::Mat dst = img(to);
  cv::min(dst, turned(cv::Rect(0, 0, to.width, to.height)), dst);  // white is see-through
}

/// A line from a to b, solid, dashed or dotted.
void dashedLine(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c, int thickness,
                Dash dash) {
  if (dash == Dash::kSolid) {
    cv::line(img, a, b, c, thickness, cv::LINE_AA);
    return;
  }
  const double on = dash == Dash::kDashed ? 8.0 : 2.0;
  const double off = dash == Dash::kDashed ? 5.0 : 4.0;
  const cv::Point2d d = b - a;
  const double length = std::hypot(d.x, d.y);
  if (length <= 0.0) return;
  const cv::Point2d u = d / length;
  for (double t = 0.0; t < length; t += on + off) {
    const double e = std::min(length, t + on);
    cv::line(img, a + u * t, a + u * e, c, thickness, cv::LINE_AA);
  }
}

void drawMarker(cv::Mat& img, cv::Point2d p, const cv::Scalar& c, Marker m, int r = 4) {
  const cv::Point q(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  switch (m) {
    case Marker::kNone:
      break;
    case Marker::kCircle:
      cv::circle(img, q, r, c, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::kSquare:
      cv::rectangle(img, {q.x - r, q.y - r}, {q.x + r, q.y + r}, c, cv::FILLED, cv::LINE_AA);
      break;
    case Marker::kCross:
      cv::line(img, {q.x - r - 1, q.y - r - 1}, {q.x + r + 1, q.y + r + 1}, c, 2, cv::LINE_AA);
      cv::line(img, {q.x - r - 1, q.y + r + 1}, {q.x + r + 1, q.y - r - 1}, c, 2, cv::LINE_AA);
      break;
  }
}

void blendRect(cv::Mat& img, cv::Rect r, const cv::Scalar& c, double alpha) {
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.area() == 0) return;
  if (alpha >= 1.0) {
    cv::rectangle(img, r, c, cv::FILLED);
    return;
  }
  cv::Mat roi = img(r);
  const cv::Mat fill(roi.size(), roi.type(), c);
  cv::addWeighted(fill, alpha, roi, 1.0 - alpha, 0.0, roi);
}

/// Ticks of a linear axis: multiples of 1, 2 or 5 × 10^k, about `want` of them.
std::vector<double> linearTicks(double lo, double hi, int want) {
  std::vector<double> out;
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / want;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return out;
}

std::vector<double> logTicks(double lo, double hi) {
  std::vector<double> out;
  const int k0 = static_cast<int>(std::floor(std::log10(lo)));
  const int k1 = static_cast<int>(std::ceil(std::log10(hi)));
  const bool many = k1 - k0 > 3;
  for (int k = k0; k <= k1; ++k) {
    for (double m : {1.0, 2.0, 5.0}) {
      if (many && m != 1.0) continue;
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push_back(v);
    }
  }
  return out;
}

std::vector<std::pair<double, std::string>> ticksOf(const Axis& a, int want) {
  if (!a.ticks.empty()) return a.ticks;
  std::vector<std::pair<double, std::string>> out;
  for (double v : a.log ? logTicks(a.lo, a.hi) : linearTicks(a.lo, a.hi, want))
    out.emplace_back(v, tickText(v));
  return out;
}

}  // namespace

cv::Scalar colour(int k) {
  static const cv::Scalar cycle[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return cycle[((k % 10) + 10) % 10];
}

std::string tickText(double v) {
  char buf[32];
  if (std::abs(v) >= 1e5 || (v != 0.0 && std::abs(v) < 1e-3)) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.4f", v);
    std::string s(buf);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0") s = "0";
    return s;
  }
  return buf;
}

// --- Panel ---------------------------------------------------------------------------------

/// Data coordinates to pixels of the plot area (whose origin is its top-left corner).
struct Panel::Mapping {
  const Axis& x;
  const Axis& y;
  int width, height;

  static double unit(const Axis& a, double v) {
    if (a.log) {
      const double l = std::log10(std::max(v, a.lo * 1e-3));
      return (l - std::log10(a.lo)) / (std::log10(a.hi) - std::log10(a.lo));
    }
    return (v - a.lo) / (a.hi - a.lo);
  }
  double px(double v) const { return unit(x, v) * (width - 1); }
  double py(double v) const {
    const double t = unit(y, v);
    return y.inverted ? t * (height - 1) : (1.0 - t) * (height - 1);
  }
  cv::Point2d at(double xv, double yv) const { return {px(xv), py(yv)}; }
};

void Panel::note(const std::vector<double>& xs, const std::vector<double>& ys) {
  for (double v : xs)
    if (std::isfinite(v)) data_x_.push_back(v);
  for (double v : ys)
    if (std::isfinite(v)) data_y_.push_back(v);
}

void Panel::line(const std::vector<double>& xs, const std::vector<double>& ys, const cv::Scalar& c,
                 const std::string& label, Marker marker, Dash dash, int thickness) {
  note(xs, ys);
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    for (std::size_t i = 0; i + 1 < xs.size() && i + 1 < ys.size(); ++i) {
      if (!std::isfinite(ys[i]) || !std::isfinite(ys[i + 1])) continue;
      dashedLine(img, m.at(xs[i], ys[i]), m.at(xs[i + 1], ys[i + 1]), c, thickness, dash);
    }
    for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i)
      if (std::isfinite(ys[i])) drawMarker(img, m.at(xs[i], ys[i]), c, marker);
  });
  if (!label.empty()) legend.push_back({label, c, LegendEntry::Kind::kLine, marker, dash});
}

void Panel::markers(const std::vector<double>& xs, const std::vector<double>& ys,
                    const cv::Scalar& c, Marker marker, const std::string& label) {
  note(xs, ys);
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i)
      if (std::isfinite(ys[i])) drawMarker(img, m.at(xs[i], ys[i]), c, marker, 5);
  });
  if (!label.empty())
    legend.push_back({label, c, LegendEntry::Kind::kMarker, marker, Dash::kSolid});
}

void Panel::errorBars(const std::vector<double>& xs, const std::vector<double>& lo,
                      const std::vector<double>& hi, const cv::Scalar& c) {
  note(xs, lo);
  note({}, hi);
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    for (std::size_t i = 0; i < xs.size() && i < lo.size() && i < hi.size(); ++i) {
      if (!std::isfinite(lo[i]) || !std::isfinite(hi[i])) continue;
      const cv::Point2d a = m.at(xs[i], lo[i]), b = m.at(xs[i], hi[i]);
      cv::line(img, a, b, c, 1, cv::LINE_AA);
      cv::line(img, a - cv::Point2d(4, 0), a + cv::Point2d(4, 0), c, 1, cv::LINE_AA);
      cv::line(img, b - cv::Point2d(4, 0), b + cv::Point2d(4, 0), c, 1, cv::LINE_AA);
    }
  });
}

void Panel::errorBarsX(const std::vector<double>& ys, const std::vector<double>& lo,
                       const std::vector<double>& hi, const cv::Scalar& c) {
  note(lo, ys);
  note(hi, {});
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    for (std::size_t i = 0; i < ys.size() && i < lo.size() && i < hi.size(); ++i) {
      if (!std::isfinite(lo[i]) || !std::isfinite(hi[i])) continue;
      const cv::Point2d a = m.at(lo[i], ys[i]), b = m.at(hi[i], ys[i]);
      cv::line(img, a, b, c, 1, cv::LINE_AA);
      cv::line(img, b - cv::Point2d(0, 3), b + cv::Point2d(0, 3), c, 1, cv::LINE_AA);
    }
  });
}

void Panel::rect(double x0, double y0, double x1, double y1, const cv::Scalar& c, double alpha) {
  note({x0, x1}, {y0, y1});
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(y0) || !std::isfinite(y1))
      return;
    const cv::Point2d a = m.at(x0, y0), b = m.at(x1, y1);
    const int left = static_cast<int>(std::lround(std::min(a.x, b.x)));
    const int top = static_cast<int>(std::lround(std::min(a.y, b.y)));
    const int right = static_cast<int>(std::lround(std::max(a.x, b.x)));
    const int bottom = static_cast<int>(std::lround(std::max(a.y, b.y)));
    blendRect(img, cv::Rect(left, top, std::max(1, right - left), std::max(1, bottom - top)), c,
              alpha);
  });
}

void Panel::hline(double yv, const cv::Scalar& c, Dash dash, int thickness) {
  note({}, {yv});
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    const double py = m.py(yv);
    dashedLine(img, {0.0, py}, {static_cast<double>(m.width), py}, c, thickness, dash);
  });
}

void Panel::vline(double xv, const cv::Scalar& c, Dash dash, int thickness) {
  note({xv}, {});
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    const double px = m.px(xv);
    dashedLine(img, {px, 0.0}, {px, static_cast<double>(m.height)}, c, thickness, dash);
  });
}

void Panel::hband(double y0, double y1, const cv::Scalar& c, double alpha) {
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    const int a = static_cast<int>(std::lround(m.py(y0)));
    const int b = static_cast<int>(std::lround(m.py(y1)));
    blendRect(img, cv::Rect(0, std::min(a, b), m.width, std::max(1, std::abs(a - b))), c, alpha);
  });
}

void Panel::text(double xv, double yv, const std::string& s, const cv::Scalar& c, double scale) {
  ops_.push_back([=](cv::Mat& img, const Mapping& m) {
    const cv::Point2d p = m.at(xv, yv);
    const cv::Size size = textSize(s, scale);
    put(img, s,
        {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)) + size.height / 2},
        scale, c);
  });
}

void Panel::autoRange(bool y_from_zero) {
  auto fit = [](Axis& a, const std::vector<double>& values, bool from_zero) {
    if (values.empty()) return;
    double lo = *std::min_element(values.begin(), values.end());
    double hi = *std::max_element(values.begin(), values.end());
    if (a.log) {
      lo = std::numeric_limits<double>::infinity();
      for (double v : values)
        if (v > 0.0) lo = std::min(lo, v);
      if (!std::isfinite(lo)) lo = 1.0;
      if (hi <= lo) hi = lo * 10.0;
      const double f = std::pow(hi / lo, 0.05);
      if (a.auto_lo) a.lo = lo / f;
      if (a.auto_hi) a.hi = hi * f;
      return;
    }
    if (from_zero && lo > 0.0) lo = 0.0;
    if (hi <= lo) hi = lo + 1.0;
    const double pad = 0.05 * (hi - lo);
    if (a.auto_lo) a.lo = (from_zero && lo == 0.0) ? 0.0 : lo - pad;
    if (a.auto_hi) a.hi = hi + pad;
  };
  fit(x, data_x_, false);
  fit(y, data_y_, y_from_zero);
}

namespace {

/// The axis with a range that can be drawn (lo < hi, and lo > 0 on a log scale).
Axis drawable(Axis a) {
  if (!std::isfinite(a.lo)) a.lo = 0.0;
  if (!std::isfinite(a.hi)) a.hi = a.lo + 1.0;
  if (a.log && a.lo <= 0.0) a.lo = a.hi > 0.0 ? a.hi / 1000.0 : 1.0;
  if (a.hi <= a.lo) a.hi = a.log ? a.lo * 10.0 : a.lo + 1.0;
  return a;
}

}  // namespace

void Panel::render(cv::Mat& canvas, const cv::Rect& area) const {
  const Axis ax = drawable(x), ay = drawable(y);
  const auto yticks = ticksOf(ay, std::clamp(area.height / 70, 2, 6));
  // Margins: tick labels and axis labels outside the plot area.
  int ytick_width = 0;
  for (const auto& t : yticks)
    ytick_width = std::max(ytick_width, textSize(t.second, kTickScale).width);
  std::size_t xtick_lines = 1;
  for (const auto& t : x.ticks) xtick_lines = std::max(xtick_lines, lines(t.second).size());
  const int title_h =
      title.empty() ? 8 : static_cast<int>(lines(title).size()) * lineHeight(kTitleScale) + 8;
  const int left = ytick_width + 12 + (y.label.empty() ? 0 : lineHeight(kLabelScale) + 6);
  const int bottom =
      10 + static_cast<int>(xtick_lines) * lineHeight(kTickScale) +
      (x.label.empty() ? 0 : static_cast<int>(lines(x.label).size()) * lineHeight(kLabelScale));
  const cv::Rect plot_rect(area.x + left, area.y + title_h, std::max(10, area.width - left - 12),
                           std::max(10, area.height - title_h - bottom));
  const auto xticks = ticksOf(ax, std::clamp(plot_rect.width / 90, 2, 7));
  const Mapping m{ax, ay, plot_rect.width, plot_rect.height};
  cv::Mat plot_area = canvas(plot_rect);

  // Grid, then the elements (clipped to the plot area by drawing into its view).
  for (const auto& t : xticks) {
    const double p = m.px(t.first);
    if (x.grid && p > 0.5 && p < plot_rect.width - 1.5)
      cv::line(plot_area, cv::Point2d(p, 0), cv::Point2d(p, plot_rect.height), kGridColour, 1);
  }
  for (const auto& t : yticks) {
    const double p = m.py(t.first);
    if (y.grid && p > 0.5 && p < plot_rect.height - 1.5)
      cv::line(plot_area, cv::Point2d(0, p), cv::Point2d(plot_rect.width, p), kGridColour, 1);
  }
  for (const Op& op : ops_) op(plot_area, m);
  cv::rectangle(canvas, plot_rect, kBlack, 1);

  // Ticks and their labels.
  for (const auto& t : xticks) {
    const double p = m.px(t.first);
    if (p < -0.5 || p > plot_rect.width + 0.5) continue;
    const int px = plot_rect.x + static_cast<int>(std::lround(p));
    const int by = plot_rect.y + plot_rect.height;
    cv::line(canvas, {px, by}, {px, by + 4}, kBlack, 1);
    putCentred(canvas, t.second, px, by + 7, kTickScale, kBlack);
  }
  for (const auto& t : yticks) {
    const double p = m.py(t.first);
    if (p < -0.5 || p > plot_rect.height + 0.5) continue;
    const int py = plot_rect.y + static_cast<int>(std::lround(p));
    cv::line(canvas, {plot_rect.x - 4, py}, {plot_rect.x, py}, kBlack, 1);
    const cv::Size size = textSize(t.second, kTickScale);
    put(canvas, t.second, {plot_rect.x - 7 - size.width, py + size.height / 2}, kTickScale, kBlack);
  }
  // Axis labels and the title.
  if (!x.label.empty()) {
    putCentred(canvas, x.label, plot_rect.x + plot_rect.width / 2,
               plot_rect.y + plot_rect.height + 10 +
                   static_cast<int>(xtick_lines) * lineHeight(kTickScale),
               kLabelScale, kBlack);
  }
  if (!y.label.empty()) {
    putVertical(canvas, y.label, area.x + lineHeight(kLabelScale) / 2 + 2,
                plot_rect.y + plot_rect.height / 2, kLabelScale, kBlack);
  }
  if (!title.empty())
    putCentred(canvas, title, plot_rect.x + plot_rect.width / 2, area.y + 4, kTitleScale, kBlack);

  // The legend in a corner of the plot area.
  if (legend.empty() || legend_place == LegendPlace::kNone) return;
  const double scale = 0.4;
  const int row = lineHeight(scale) + 2, sample = 26;
  int text_w = 0;
  for (const LegendEntry& e : legend) text_w = std::max(text_w, textSize(e.label, scale).width);
  const int w = sample + 14 + text_w + 8, h = static_cast<int>(legend.size()) * row + 8;
  int lx = plot_rect.x + 8, ly = plot_rect.y + 8;
  switch (legend_place) {
    case LegendPlace::kUpperRight:
      lx = plot_rect.x + plot_rect.width - w - 8;
      break;
    case LegendPlace::kLowerRight:
      lx = plot_rect.x + plot_rect.width - w - 8;
      ly = plot_rect.y + plot_rect.height - h - 8;
      break;
    case LegendPlace::kLowerLeft:
      ly = plot_rect.y + plot_rect.height - h - 8;
      break;
    case LegendPlace::kUpperCenter:
      lx = plot_rect.x + (plot_rect.width - w) / 2;
      break;
    default:
      break;
  }
  blendRect(canvas, cv::Rect(lx, ly, w, h), kWhite, 0.85);
  cv::rectangle(canvas, cv::Rect(lx, ly, w, h), cv::Scalar(200, 200, 200), 1);
  int yy = ly + 4;
  for (const LegendEntry& e : legend) {
    const int cy = yy + row / 2;
    const cv::Point2d a(lx + 6, cy), b(lx + 6 + sample, cy);
    switch (e.kind) {
      case LegendEntry::Kind::kLine:
        dashedLine(canvas, a, b, e.colour, 2, e.dash);
        drawMarker(canvas, (a + b) / 2, e.colour, e.marker);
        break;
      case LegendEntry::Kind::kMarker:
        drawMarker(canvas, (a + b) / 2, e.colour, e.marker, 5);
        break;
      case LegendEntry::Kind::kBox:
        blendRect(canvas, cv::Rect(lx + 6, cy - 5, sample, 10), e.colour, 1.0);
        break;
    }
    const cv::Size size = textSize(e.label, scale);
    put(canvas, e.label, {lx + 6 + sample + 8, cy + size.height / 2}, scale, kBlack);
    yy += row;
  }
}

// --- Figure --------------------------------------------------------------------------------

cv::Mat Figure::render() const {
  cv::Mat canvas(height_, width_, CV_8UC3, kWhite);
  int top = 6;
  if (!title.empty()) {
    putCentred(canvas, title, width_ / 2, top + 4, kTitleScale, kBlack);
    top += static_cast<int>(lines(title).size()) * lineHeight(kTitleScale) + 8;
  }
  // The figure's legend: entries in rows along the bottom.
  const double scale = 0.4;
  const int row = lineHeight(scale) + 4, sample = 26;
  std::vector<std::vector<const LegendEntry*>> rows;
  int x = 0;
  for (const LegendEntry& e : legend) {
    const int w = sample + 10 + textSize(e.label, scale).width + 24;
    if (rows.empty() || x + w > width_ - 40) {
      rows.emplace_back();
      x = 0;
    }
    rows.back().push_back(&e);
    x += w;
  }
  const int legend_h = rows.empty() ? 0 : static_cast<int>(rows.size()) * row + 10;
  const int n = std::max<int>(1, static_cast<int>(panels_.size()));
  const int panel_w = width_ / n;
  for (int k = 0; k < static_cast<int>(panels_.size()); ++k) {
    panels_[static_cast<std::size_t>(k)].render(
        canvas, cv::Rect(k * panel_w, top, panel_w, height_ - top - legend_h - 4));
  }
  int yy = height_ - legend_h;
  for (const auto& r : rows) {
    int total = 0;
    for (const LegendEntry* e : r) total += sample + 10 + textSize(e->label, scale).width + 24;
    int xx = (width_ - total) / 2;
    const int cy = yy + row / 2;
    for (const LegendEntry* e : r) {
      const cv::Point2d a(xx, cy), b(xx + sample, cy);
      if (e->kind == LegendEntry::Kind::kBox) {
        blendRect(canvas, cv::Rect(xx, cy - 5, sample, 10), e->colour, 1.0);
      } else if (e->kind == LegendEntry::Kind::kMarker) {
        drawMarker(canvas, (a + b) / 2, e->colour, e->marker, 5);
      } else {
        dashedLine(canvas, a, b, e->colour, 2, e->dash);
        drawMarker(canvas, (a + b) / 2, e->colour, e->marker);
      }
      const cv::Size size = textSize(e->label, scale);
      put(canvas, e->label, {xx + sample + 10, cy + size.height / 2}, scale, kBlack);
      xx += sample + 10 + size.width + 24;
    }
    yy += row;
  }
  return canvas;
}

void Figure::save(const std::string& path) const {
  const cv::Mat img = render();
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace plot
