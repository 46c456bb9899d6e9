// handtrack_reproduce: reproduces the quantitative evaluation of the paper (Oikonomidis,
// Kyriazis & Argyros, BMVC 2011, Sec. 3 and Fig. 2) on the library's synthetic sequence.
//
// Four experiments, one per panel of Fig. 2:
//   budget     Δ against the PSO budget, particles × generations (Fig. 2a), at 500 mm, no noise
//   distance   Δ against the mean distance of the hand from the camera (Fig. 2b), 64 × 25
//   noise      Δ against Gaussian depth noise σ and against the fraction of flipped skin labels
//              (Fig. 2c), 64 × 25, 500 mm: a depth sweep (no skin noise), a skin sweep (no depth
//              noise) and one cell with both at their largest values
//   viewpoint  Δ for the 8 camera placements of SequenceOptions::paperViewpoints() (Fig. 2d)
// the shape experiment of issue 14 (shape: hands of other shapes tracked with the default,
// a calibrated and the true model; docs/calibration.md), and the single-frame experiment of
// Fig. 4:
//   init       45 frames at regular intervals of the sequence, each estimated from no prior
//              by PoseInitializer --repetitions times (seed base + repetition); the error of an
//              estimate is the mean distance of its 21 keypoints to the ground truth's. Writes
//              DIR/init.csv (one row per estimate), DIR/init_histogram.csv (5 mm bins) and
//              DIR/init.png, and prints the share within 40 mm as "within_40mm" (paper: 0.74).
// and the realistic-scene experiment of issue 13 (docs/scenes.md):
//   scene      Δ with each scene element alone (forearm bare / sleeve, body, skin distractor,
//              background, over- and under-exposure, white balance, Kinect depth), all of them
//              and the hand-only baseline, for colour + depth (the combined segmentation) and
//              depth only, plus all elements with the paper's skin segmentation, at each of
//              --distances (default 500, 750, 1000 mm); frames go through ObservationBuilder
//              and the tracker initialises itself; per cell Δ (median, mean, p90 over the
//              frames the hand is visible), % frames with a hand found, % in state tracking,
//              lost frames, frames/s. Writes DIR/scene.csv (one row per run),
//              DIR/scene_summary.csv, DIR/scene_frames.csv (one row per frame), DIR/scene.png.
//
// A run tracks the whole sequence once, started at its first ground truth (automatic
// initialisation is not part of this evaluation), with tracker seed base + repetition; the
// sequence's noise seed is the same number, so noisy cells see fresh noise in every repetition.
// A run's Δ is the paper's: the per-frame phalanx end point error averaged over the sequence.
// A cell's figure is the median of its runs' Δ over the repetitions (20 in the paper).
//
// Output (DIR = --output): DIR/<experiment>.csv, one row per run, written as the runs finish;
// DIR/<experiment>_summary.csv, one row per cell; DIR/<experiment>.png, drawn in-process with
// OpenCV (reproduce_plots.hpp, on plot.hpp), unless --no-plot; progress on stderr; one last line
// of JSON on stdout with the medians.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <handtrack/handtrack.hpp>

#include "reproduce_plots.hpp"
#include "scene_rows.hpp"

namespace {

constexpr const char* kProgram = "handtrack_reproduce";
constexpr double kPi = 3.14159265358979323846;

/// A bad command line: reported on one line, exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<std::string> splitList(const std::string& option, const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (item.empty()) throw UsageError(option + ": empty entry in the list '" + text + "'");
    items.push_back(item);
  }
  if (items.empty()) throw UsageError(option + ": the list is empty");
  return items;
}

std::vector<int> parsePositiveInts(const std::string& option, const std::string& text) {
  std::vector<int> values;
  for (const std::string& s : splitList(option, text)) {
    std::size_t used = 0;
    long v = 0;
    try {
      v = std::stol(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size()) throw UsageError(option + ": '" + s + "' is not an integer");
    if (v <= 0 || v > 100000) throw UsageError(option + ": " + s + " must be in [1, 100000]");
    values.push_back(static_cast<int>(v));
  }
  return values;
}

std::vector<double> parseDoubles(const std::string& option, const std::string& text, double lo,
                                 double hi) {
  std::vector<double> values;
  for (const std::string& s : splitList(option, text)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || !std::isfinite(v))
      throw UsageError(option + ": '" + s + "' is not a number");
    if (v < lo || v > hi) {
      std::ostringstream m;
      m << option << ": " << s << " must be in [" << lo << ", " << hi << "]";
      throw UsageError(m.str());
    }
    values.push_back(v);
  }
  return values;
}

/// Shortest decimal text of a value ("500", "0.05"), for cell names and CSV.
std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

/// One cell of an experiment: the settings of its runs.
struct Cell {
  std::string key;     ///< name in the JSON line and the CSVs ("32x15", "1500", ...)
  std::string series;  ///< noise: "depth", "skin" or "both"; empty otherwise
  int particles = 64;
  int generations = 25;
  handtrack::synth::SequenceOptions sequence;
  int viewpoint = -1;  ///< index into paperViewpoints(), or -1
};

struct RunResult {
  int repetition = 0;
  std::uint64_t seed = 0;
  double mean_delta = 0.0;
  double median_delta = 0.0;
  double p90_delta = 0.0;
  double max_delta = 0.0;
  double fps = 0.0;
  double seconds = 0.0;  // tracking time only
};

const char* kRunHeader =
    "experiment,cell,series,particles,generations,distance_mm,depth_noise_mm,skin_flip_fraction,"
    "viewpoint,azimuth_deg,elevation_deg,frames,repetition,seed,mean_delta_mm,median_delta_mm,"
    "p90_delta_mm,max_delta_mm,fps,track_seconds";
const char* kSummaryHeader =
    "experiment,cell,series,particles,generations,distance_mm,depth_noise_mm,skin_flip_fraction,"
    "viewpoint,azimuth_deg,elevation_deg,frames,repetitions,median_delta_mm,mean_delta_mm,"
    "min_delta_mm,max_delta_mm,median_fps";

std::string cellColumns(const std::string& experiment, const Cell& c) {
  std::ostringstream s;
  s << experiment << "," << c.key << "," << c.series << "," << c.particles << "," << c.generations
    << "," << num(c.sequence.distance_mm) << "," << num(c.sequence.depth_noise_mm) << ","
    << num(c.sequence.skin_flip_fraction) << ",";
  if (c.viewpoint >= 0) s << c.viewpoint;
  s << "," << fixed(c.sequence.viewpoint_azimuth_rad * 180.0 / kPi, 1) << ","
    << fixed(c.sequence.viewpoint_elevation_rad * 180.0 / kPi, 1) << "," << c.sequence.frames;
  return s.str();
}

std::string cellLabel(const std::string& experiment, const Cell& c) {
  if (experiment == "budget") return c.key;
  if (experiment == "distance") return c.key + " mm";
  if (experiment == "noise") {
    return "sigma " + num(c.sequence.depth_noise_mm) + " mm, flip " +
           num(c.sequence.skin_flip_fraction);
  }
  return "viewpoint " + c.key + " (az " + fixed(c.sequence.viewpoint_azimuth_rad * 180.0 / kPi, 0) +
         ", el " + fixed(c.sequence.viewpoint_elevation_rad * 180.0 / kPi, 0) + ")";
}

/// Tracks the whole sequence of `cell` once with the given seed.
RunResult runOnce(const handtrack::HandModel& model, handtrack::Renderer& frame_renderer,
                  const Cell& cell, int threads, std::uint64_t seed, bool live,
                  const std::string& label) {
  handtrack::synth::SequenceOptions so = cell.sequence;
  so.seed = seed;
  handtrack::synth::SyntheticSequence sequence(model, frame_renderer, so);
  handtrack::TrackerOptions to;
  to.particles = cell.particles;
  to.generations = cell.generations;
  to.renderer.threads = threads;
  to.seed = seed;
  // The paper's tracking protocol: started at the ground truth, never re-initialised.
  to.auto_initialize = false;
  handtrack::Tracker tracker(model, to);
  tracker.reset(sequence.groundTruth(0));

  handtrack::synth::SyntheticFrame frame;
  std::vector<double> delta;
  delta.reserve(static_cast<std::size_t>(sequence.size()));
  double seconds = 0.0;
  for (int i = 0; i < sequence.size(); ++i) {
    sequence.frame(i, frame);
    const auto t0 = std::chrono::steady_clock::now();
    const handtrack::TrackResult r = tracker.track(frame.observation);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    delta.push_back(handtrack::eval::phalanxEndpointError(model, r.pose, frame.truth));
    if (live && (i % 10 == 9 || i + 1 == sequence.size())) {
      std::cerr << "\r" << label << ": frame " << (i + 1) << "/" << sequence.size() << "   "
                << std::flush;
    }
  }
  if (live) std::cerr << "\r" << std::string(label.size() + 24, ' ') << "\r";
  const handtrack::eval::SequenceError e = handtrack::eval::summarize(delta);
  RunResult out;
  out.seed = seed;
  out.mean_delta = e.mean;
  out.median_delta = e.median;
  out.p90_delta = e.p90;
  out.max_delta = e.max;
  out.seconds = seconds;
  out.fps = seconds > 0.0 ? static_cast<double>(sequence.size()) / seconds : 0.0;
  return out;
}

void writeOrThrow(std::ofstream& out, const std::string& path) {
  out.flush();
  if (!out) throw std::runtime_error("writing " + path + " failed: " + std::strerror(errno));
}

/// Writes `text` to `path` (replacing it).
void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  out << text;
  writeOrThrow(out, path);
}

/// Draws DIR/<experiment>.png with `draw(png)` unless `skip`, saying what became of it; the
/// PNG's path for the JSON line, or null. A plot that fails leaves the CSVs complete (exit 0).
nlohmann::ordered_json plotAndSay(bool skip, const std::string& png,
                                  const std::function<void(const std::string&)>& draw) {
  if (skip) return nullptr;
  try {
    draw(png);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": no plot: " << e.what() << "; the CSVs are complete\n";
    return nullptr;
  }
  std::cerr << kProgram << ": wrote " << png << "\n";
  return png;
}

/// Ends an experiment's JSON line with the plot and the wall time since `start`, and prints it.
void printJsonLine(nlohmann::ordered_json& j, const nlohmann::ordered_json& png,
                   std::chrono::steady_clock::time_point start) {
  j["plot"] = png;
  j["seconds"] =
      std::round(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() *
                 10.0) /
      10.0;
  std::cout << j.dump() << std::endl;
}

// Fig. 4: single-frame pose estimation on frames spread over the sequence.
int runInitExperiment(int repetitions, int frames, int threads, long long seed,
                      const std::string& output, bool no_plot) {
  if (repetitions <= 0 || frames <= 0 || threads < 0 || threads > 1024 || seed < 0 ||
      output.empty()) {
    std::cerr << kProgram << ": --repetitions and --frames must be positive, --threads in "
              << "[0, 1024], --seed >= 0 and --output not empty\n";
    return 2;
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    const std::filesystem::path dir(output);
    std::filesystem::create_directories(dir);
    const std::string runs_path = (dir / "init.csv").string();
    const std::string hist_path = (dir / "init_histogram.csv").string();
    const std::string png_path = (dir / "init.png").string();
    std::ofstream runs_csv(runs_path);
    if (!runs_csv)
      throw std::runtime_error("cannot write " + runs_path + ": " + std::strerror(errno));
    runs_csv << "frame,repetition,seed,error_mm,energy,confidence,mirrored,seconds\n";

    const handtrack::HandModel model;
    handtrack::RendererOptions ro;
    ro.backend = handtrack::RendererBackend::kCpu;
    ro.threads = threads;
    auto renderer = handtrack::createRenderer(ro);
    handtrack::synth::SequenceOptions so;  // the default sequence: 360 frames at 0.5 m
    handtrack::synth::SyntheticSequence sequence(model, *renderer, so);
    const handtrack::InitializerOptions io;
    handtrack::PoseInitializer initializer(model, *renderer, io);
    const int count = std::min(frames, sequence.size());
    std::cerr << kProgram << ": init, " << count << " frames x " << repetitions << " repetitions, "
              << io.starts() << " starts, " << io.evaluations()
              << " hypotheses per estimate; renderer: " << renderer->info() << "\n";

    std::vector<double> errors, seconds;
    handtrack::synth::SyntheticFrame frame;
    for (int k = 0; k < count; ++k) {
      // Frames at regular intervals: 45 of 360 are frames 0, 8, ..., 352.
      const int index = static_cast<int>(static_cast<long long>(k) * sequence.size() / count);
      sequence.frame(index, frame);
      for (int r = 0; r < repetitions; ++r) {
        const std::uint64_t s = static_cast<std::uint64_t>(seed) + static_cast<std::uint64_t>(r);
        const handtrack::InitializerResult res = initializer.estimate(frame.observation, s);
        const double e = handtrack::eval::keypointError(model, res.pose, frame.truth);
        errors.push_back(e);
        seconds.push_back(res.seconds);
        runs_csv << index << "," << r << "," << s << "," << fixed(e, 3) << ","
                 << fixed(res.energy, 4) << "," << fixed(res.confidence, 4) << ","
                 << (res.mirrored ? 1 : 0) << "," << fixed(res.seconds, 4) << "\n";
        writeOrThrow(runs_csv, runs_path);
      }
      std::cerr << "init frame " << index << " (" << k + 1 << "/" << count << "): median error "
                << fixed(handtrack::eval::percentile(
                             std::vector<double>(errors.end() - repetitions, errors.end()), 0.5),
                         1)
                << " mm\n";
    }
    runs_csv.close();

    // Histogram in 5 mm bins up to 200 mm, the last bin holding everything beyond.
    constexpr double kBin = 5.0;
    constexpr int kBins = 41;
    std::vector<int> hist(kBins, 0);
    for (double e : errors)
      hist[static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(e / kBin)))]++;
    {
      std::ofstream out(hist_path);
      if (!out) throw std::runtime_error("cannot write " + hist_path + ": " + std::strerror(errno));
      out << "bin_start_mm,bin_end_mm,count,fraction\n";
      for (int b = 0; b < kBins; ++b) {
        out << fixed(b * kBin, 1) << ","
            << (b == kBins - 1 ? std::string("inf") : fixed((b + 1) * kBin, 1)) << ","
            << hist[static_cast<std::size_t>(b)] << ","
            << fixed(static_cast<double>(hist[static_cast<std::size_t>(b)]) /
                         static_cast<double>(errors.size()),
                     5)
            << "\n";
      }
      writeOrThrow(out, hist_path);
    }
    const auto within = static_cast<double>(std::count_if(errors.begin(), errors.end(),
                                                          [](double e) { return e <= 40.0; })) /
                        static_cast<double>(errors.size());
    std::cerr << kProgram << ": wrote " << runs_path << " and " << hist_path << "\n";
    std::vector<double> fractions;
    for (int n : hist)
      fractions.push_back(static_cast<double>(n) / static_cast<double>(errors.size()));
    const nlohmann::ordered_json png = plotAndSay(no_plot, png_path, [&](const std::string& to) {
      reproduce_plots::init(fractions, kBin, to);
    });
    nlohmann::ordered_json j;
    j["experiment"] = "init";
    j["within_40mm"] = std::round(within * 1e4) / 1e4;
    j["median_error_mm"] = std::round(handtrack::eval::percentile(errors, 0.5) * 100.0) / 100.0;
    j["p90_error_mm"] = std::round(handtrack::eval::percentile(errors, 0.9) * 100.0) / 100.0;
    j["median_seconds_per_estimate"] =
        std::round(handtrack::eval::percentile(seconds, 0.5) * 1e4) / 1e4;
    j["frames"] = count;
    j["repetitions"] = repetitions;
    j["estimates"] = errors.size();
    j["starts"] = io.starts();
    j["hypotheses_per_estimate"] = io.evaluations();
    j["seed"] = seed;
    j["renderer"] = renderer->info();
    j["csv"] = runs_path;
    j["histogram_csv"] = hist_path;
    printJsonLine(j, png, start);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// --- The scene experiment (issue 13): Δ in realistic synthetic scenes ---------------------
//
// Rows: the hand-only baseline, each scene element alone, all of them; series: colour + depth
// (the combined segmentation) and depth only (an empty colour image); one more row, all
// elements with the paper's skin segmentation. Each cell runs at every --distances value.
// Every frame goes the way a camera frame does: the scene's colour and scene_depth through
// ObservationBuilder::build with the tracker's hand prior, then Tracker::track with
// automatic initialisation (the first frame and every loss initialise from the frame alone).

using handtrack_examples::SceneRow;
using handtrack_examples::sceneRows;

struct SceneSeries {
  std::string key;  ///< "colour_depth", "depth_only", "skin"
  handtrack::SegmentationMethod method;
  bool colour;
  bool cut_wrist = true;  ///< ObservationBuilderOptions::cut_wrist (--no-wrist-cut: off)
};

/// The row "all, skin (paper)" is "all" in the "skin" series.
constexpr const char* kSceneSkinRow = "all";

struct SceneStats {
  std::vector<double> delta;  // per visible frame
  std::int64_t frames = 0, visible = 0, found = 0, tracking = 0, lost = 0, builder_errors = 0;
  double build_seconds = 0.0, track_seconds = 0.0, render_seconds = 0.0;

  void add(const SceneStats& o) {
    delta.insert(delta.end(), o.delta.begin(), o.delta.end());
    frames += o.frames;
    visible += o.visible;
    found += o.found;
    tracking += o.tracking;
    lost += o.lost;
    builder_errors += o.builder_errors;
    build_seconds += o.build_seconds;
    track_seconds += o.track_seconds;
    render_seconds += o.render_seconds;
  }
  double pct(std::int64_t k) const {
    return frames > 0 ? 100.0 * static_cast<double>(k) / static_cast<double>(frames) : 0.0;
  }
  double fps() const {
    const double s = build_seconds + track_seconds;
    return s > 0.0 ? static_cast<double>(frames) / s : 0.0;
  }
  /// Δ statistics over the visible frames: median, mean, p90 (NaN without any).
  std::array<double, 3> deltaStats() const {
    if (delta.empty()) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      return {nan, nan, nan};
    }
    const handtrack::eval::SequenceError e = handtrack::eval::summarize(delta);
    return {e.median, e.mean, e.p90};
  }
  /// The CSV columns after the cell's: visible frames .. render_ms.
  std::string columns() const {
    const auto d = deltaStats();
    const double n = frames > 0 ? static_cast<double>(frames) : 1.0;
    std::ostringstream s;
    s << visible << "," << fixed(d[0], 4) << "," << fixed(d[1], 4) << "," << fixed(d[2], 4) << ","
      << fixed(pct(found), 2) << "," << fixed(pct(tracking), 2) << "," << lost << ","
      << builder_errors << "," << fixed(fps(), 2) << "," << fixed(1000.0 * build_seconds / n, 3)
      << "," << fixed(1000.0 * track_seconds / n, 3) << ","
      << fixed(1000.0 * render_seconds / n, 3);
    return s.str();
  }
};

const char* kSceneCellHeader =
    "experiment,cell,series,method,distance_mm,forearm,body,body_distance_mm,skin_distractor,"
    "background,exposure,wb_b,wb_g,wb_r,kinect_depth,particles,generations,frames";
const char* kSceneStatsHeader =
    "visible_frames,median_delta_mm,mean_delta_mm,p90_delta_mm,found_pct,tracking_pct,"
    "lost_frames,builder_errors,fps,build_ms,track_ms,render_ms";

std::string sceneCellColumns(const SceneRow& row, const SceneSeries& series, double distance,
                             int particles, int generations, int frames) {
  const handtrack::synth::SceneOptions& s = row.scene;
  std::ostringstream o;
  o << "scene," << row.key << "," << series.key << "," << handtrack::toString(series.method) << ","
    << num(distance) << "," << handtrack::synth::toString(s.forearm) << "," << s.body << ","
    << num(s.body_distance_mm) << "," << s.skin_distractor << "," << s.background << ","
    << num(s.exposure) << "," << num(s.white_balance[0]) << "," << num(s.white_balance[1]) << ","
    << num(s.white_balance[2]) << "," << s.kinect_depth << "," << particles << "," << generations
    << "," << frames;
  return o.str();
}

/// Tracks one sequence of a scene cell; appends one line per frame to `frames_csv`.
SceneStats runSceneOnce(const handtrack::HandModel& model, handtrack::Renderer& frame_renderer,
                        const SceneRow& row, const SceneSeries& series, double distance, int frames,
                        int particles, int generations, int threads, std::uint64_t seed,
                        int repetition, std::ostream& frames_csv, std::string& builder_error,
                        bool live, const std::string& label) {
  handtrack::synth::SequenceOptions so;
  so.frames = frames;
  so.distance_mm = distance;
  so.scene = row.scene;
  so.seed = seed;
  handtrack::synth::SyntheticSequence sequence(model, frame_renderer, so);
  handtrack::TrackerOptions to;
  to.particles = particles;
  to.generations = generations;
  to.renderer.threads = threads;
  to.seed = seed;
  handtrack::Tracker tracker(model, to);
  handtrack::ObservationBuilderOptions bo;
  bo.method = series.method;
  bo.cut_wrist = series.cut_wrist;
  handtrack::ObservationBuilder builder(bo);

  const handtrack::CameraIntrinsics& cam = so.camera;
  const std::size_t n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  handtrack::synth::SyntheticFrame frame;
  handtrack::Observation obs;
  SceneStats st;
  using Clock = std::chrono::steady_clock;
  for (int i = 0; i < sequence.size(); ++i) {
    const auto t0 = Clock::now();
    sequence.frame(i, frame);
    const auto t1 = Clock::now();
    const cv::Mat color =
        series.colour ? cv::Mat(cam.height, cam.width, CV_8UC3, frame.color_bgr.data()) : cv::Mat();
    const cv::Mat depth(cam.height, cam.width, CV_32FC1, frame.scene_depth.data());
    handtrack::BuildReport report;
    bool found = false;
    try {
      builder.build(color, depth, cam, obs, tracker.handPrior(), &report);
      found = report.hand_found;
    } catch (const handtrack::InvalidArgument& e) {
      // A builder without depth-only segmentation rejects the empty colour image: the frame
      // counts as "no hand found" and the tracker sees an empty observation.
      if (series.colour) throw;
      ++st.builder_errors;
      if (builder_error.empty()) builder_error = e.what();
      obs.camera = cam;
      obs.depth.assign(n, 0.0F);
      obs.skin.assign(n, 0);
      obs.roi = {0, 0, cam.width, cam.height};
    }
    const auto t2 = Clock::now();
    const handtrack::TrackResult r = tracker.track(obs);
    const auto t3 = Clock::now();
    const bool visible = std::any_of(frame.observation.depth.begin(), frame.observation.depth.end(),
                                     [](float z) { return z > 0.0F; });
    const double delta = handtrack::eval::phalanxEndpointError(model, r.pose, frame.truth);
    const double build_s = std::chrono::duration<double>(t2 - t1).count();
    const double track_s = std::chrono::duration<double>(t3 - t2).count();
    ++st.frames;
    st.render_seconds += std::chrono::duration<double>(t1 - t0).count();
    st.build_seconds += build_s;
    st.track_seconds += track_s;
    if (visible) {
      ++st.visible;
      st.delta.push_back(delta);
    }
    st.found += found ? 1 : 0;
    st.tracking += r.state == handtrack::TrackerState::kTracking ? 1 : 0;
    st.lost += r.state == handtrack::TrackerState::kLost ? 1 : 0;
    frames_csv << row.key << "," << series.key << "," << num(distance) << "," << repetition << ","
               << i << "," << (visible ? 1 : 0) << "," << (found ? 1 : 0) << ","
               << handtrack::toString(r.state) << "," << fixed(r.confidence, 4) << ","
               << fixed(delta, 3) << "," << fixed(1000.0 * build_s, 3) << ","
               << fixed(1000.0 * track_s, 3) << "\n";
    if (live && (i % 10 == 9 || i + 1 == sequence.size())) {
      std::cerr << "\r" << label << ": frame " << (i + 1) << "/" << sequence.size() << "   "
                << std::flush;
    }
  }
  if (live) std::cerr << "\r" << std::string(label.size() + 24, ' ') << "\r";
  return st;
}

struct SceneArgs {
  int repetitions = 1;
  int frames = 360;
  int threads = 0;
  long long seed = 1;
  int particles = 64;
  int generations = 25;
  std::vector<double> distances{500.0, 750.0, 1000.0};
  std::vector<std::string> rows;  ///< empty: every row
  bool cut_wrist = true;          ///< false: --no-wrist-cut (the forearm stays in the observation)
  std::string output;
  bool no_plot = false;
};

int runSceneExperiment(const SceneArgs& a) {
  try {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<SceneSeries> both = {
        {"colour_depth", handtrack::SegmentationMethod::kCombined, true, a.cut_wrist},
        {"depth_only", handtrack::SegmentationMethod::kDepth, false, a.cut_wrist}};
    const SceneSeries skin{"skin", handtrack::SegmentationMethod::kSkin, true, a.cut_wrist};
    struct SceneCell {
      SceneRow row;
      SceneSeries series;
    };
    std::vector<SceneCell> cells;
    std::vector<SceneRow> rows = sceneRows();
    for (const std::string& key : a.rows) {
      if (std::none_of(rows.begin(), rows.end(), [&](const SceneRow& r) { return r.key == key; }) &&
          key != "all_skin") {
        std::string known;
        for (const SceneRow& r : rows) known += r.key + ", ";
        throw UsageError("--rows: unknown row '" + key + "' (" + known + "all_skin)");
      }
    }
    auto wanted = [&](const std::string& key) {
      return a.rows.empty() || std::find(a.rows.begin(), a.rows.end(), key) != a.rows.end();
    };
    for (const SceneRow& r : rows) {
      if (!wanted(r.key)) continue;
      for (const SceneSeries& s : both) cells.push_back({r, s});
    }
    if (wanted("all_skin")) {
      for (const SceneRow& r : rows) {
        if (r.key == kSceneSkinRow) cells.push_back({r, skin});
      }
    }

    const std::filesystem::path dir(a.output);
    std::filesystem::create_directories(dir);
    const std::string runs_path = (dir / "scene.csv").string();
    const std::string summary_path = (dir / "scene_summary.csv").string();
    const std::string frames_path = (dir / "scene_frames.csv").string();
    const std::string png_path = (dir / "scene.png").string();
    std::ofstream runs_csv(runs_path);
    std::ofstream frames_csv(frames_path);
    if (!runs_csv)
      throw std::runtime_error("cannot write " + runs_path + ": " + std::strerror(errno));
    if (!frames_csv)
      throw std::runtime_error("cannot write " + frames_path + ": " + std::strerror(errno));
    runs_csv << kSceneCellHeader << ",repetition,seed," << kSceneStatsHeader << "\n";
    frames_csv << "cell,series,distance_mm,repetition,frame,visible,found,state,confidence,"
                  "delta_mm,build_ms,track_ms\n";
    std::ostringstream summary;
    summary << kSceneCellHeader << ",repetitions," << kSceneStatsHeader << "\n";

    const handtrack::HandModel model;
    handtrack::RendererOptions ro;
    ro.backend = handtrack::RendererBackend::kCpu;
    ro.threads = a.threads;
    auto frame_renderer = handtrack::createRenderer(ro);
    const bool live = isatty(STDERR_FILENO) != 0;
    std::string renderer_info;
    {
      handtrack::TrackerOptions to;
      to.renderer.threads = a.threads;
      renderer_info = handtrack::Tracker(model, to).renderer().info();
    }
    std::cerr << kProgram << ": scene, " << cells.size() << " cells x " << a.distances.size()
              << " distances x " << a.repetitions << " repetitions x " << a.frames << " frames, "
              << a.particles << " x " << a.generations << "; tracker renderer: " << renderer_info
              << "\n";

    nlohmann::ordered_json median = nlohmann::ordered_json::object();
    nlohmann::ordered_json found = nlohmann::ordered_json::object();
    nlohmann::ordered_json tracking = nlohmann::ordered_json::object();
    nlohmann::ordered_json lost = nlohmann::ordered_json::object();
    std::int64_t builder_errors = 0;
    std::string builder_error;
    std::vector<reproduce_plots::SceneCell> plotted;
    auto rounded = [](double v, double scale) {
      return std::isfinite(v) ? nlohmann::ordered_json(std::round(v * scale) / scale)
                              : nlohmann::ordered_json(nullptr);
    };
    for (const SceneCell& cell : cells) {
      for (double d : a.distances) {
        const std::string label =
            "scene " + cell.row.key + " / " + cell.series.key + " at " + num(d) + " mm";
        const std::string columns =
            sceneCellColumns(cell.row, cell.series, d, a.particles, a.generations, a.frames);
        SceneStats total;
        for (int r = 0; r < a.repetitions; ++r) {
          const std::uint64_t s =
              static_cast<std::uint64_t>(a.seed) + static_cast<std::uint64_t>(r);
          const SceneStats st = runSceneOnce(
              model, *frame_renderer, cell.row, cell.series, d, a.frames, a.particles,
              a.generations, a.threads, s, r, frames_csv, builder_error, live,
              label + " rep " + std::to_string(r + 1) + "/" + std::to_string(a.repetitions));
          writeOrThrow(frames_csv, frames_path);
          runs_csv << columns << "," << r << "," << s << "," << st.columns() << "\n";
          writeOrThrow(runs_csv, runs_path);
          total.add(st);
        }
        summary << columns << "," << a.repetitions << "," << total.columns() << "\n";
        const auto ds = total.deltaStats();
        builder_errors += total.builder_errors;
        const std::string key = num(d);
        median[cell.series.key][cell.row.key][key] = rounded(ds[0], 1000.0);
        found[cell.series.key][cell.row.key][key] = rounded(total.pct(total.found), 100.0);
        tracking[cell.series.key][cell.row.key][key] = rounded(total.pct(total.tracking), 100.0);
        lost[cell.series.key][cell.row.key][key] = total.lost;
        plotted.push_back({cell.row.key, cell.series.key, d, ds[0], ds[2], total.pct(total.found),
                           total.pct(total.tracking)});
        std::cerr << label << ": median delta " << fixed(ds[0], 2) << " mm (mean "
                  << fixed(ds[1], 2) << ", p90 " << fixed(ds[2], 2) << "), found "
                  << fixed(total.pct(total.found), 1) << " %, tracking "
                  << fixed(total.pct(total.tracking), 1) << " %, lost " << total.lost << ", "
                  << fixed(total.fps(), 1) << " fps\n";
      }
    }
    runs_csv.close();
    frames_csv.close();
    writeTextFile(summary_path, summary.str());
    std::cerr << kProgram << ": wrote " << runs_path << ", " << summary_path << " and "
              << frames_path << "\n";
    if (builder_errors > 0) {
      std::cerr << kProgram << ": " << builder_errors
                << " depth-only frames were rejected by the builder and count as no hand: "
                << builder_error << "\n";
    }
    const nlohmann::ordered_json png = plotAndSay(a.no_plot, png_path, [&](const std::string& to) {
      reproduce_plots::scene(plotted, a.frames, a.repetitions, a.particles, a.generations, to);
    });
    nlohmann::ordered_json j;
    j["experiment"] = "scene";
    j["median_delta_mm"] = median;
    j["found_pct"] = found;
    j["tracking_pct"] = tracking;
    j["lost_frames"] = lost;
    j["builder_errors"] = builder_errors;
    j["distances_mm"] = a.distances;
    j["repetitions"] = a.repetitions;
    j["frames"] = a.frames;
    j["particles"] = a.particles;
    j["generations"] = a.generations;
    j["seed"] = a.seed;
    j["renderer"] = renderer_info;
    j["csv"] = runs_path;
    j["summary_csv"] = summary_path;
    j["frames_csv"] = frames_path;
    printJsonLine(j, png, start);
  } catch (const UsageError& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// The shape experiment (issue 14): hands of other shapes than the model's, tracked with the
// default model, with a model calibrated by ShapeCalibrator on `calibration_frames` frames
// spread over the sequence (every frame by default, as handtrack_track --calibrate 120 would
// see them; with the default model's tracked poses as the starting poses), and
// with the true model. Errors are measured across models (each pose's keypoints with its own
// model, eval::keypointError's four-model form). Writes DIR/shape.csv (one row per case and
// model and tracking run), DIR/shape_calibration.csv (one row per case: the shape's errors),
// DIR/shape.png. Each model tracks each hand --tracking-runs times (seeds seed, seed + 1, ...);
// the figures are those of the median run. With --scene ROW (a row of the scene experiment,
// e.g. all) every hand is a second case, "<hand>+ROW", seen in that realistic scene: each frame's
// colour and scene_depth go through ObservationBuilder (combined segmentation, the tracker's
// hand prior, hand_length_mm of the true hand) before every tracker and the calibration.
// --calibration-only skips the tracking with the calibrated and the true model. --passes N sets
// ShapeCalibratorOptions::passes (each further pass tracks the calibration frames again with the
// last pass's fit and calibrates again from those poses).
struct ShapeCase {
  std::string key;  ///< "scale0.8", "variant1", ...
  handtrack::ShapeParameters shape;
};

struct ShapeRun {
  handtrack::eval::SequenceError keypoint;  ///< 21 keypoints across models, mm
  double mean_delta = 0.0;                  ///< phalanx end points across models, mm
  double median_confidence = 0.0;
  double mean_confidence = 0.0;
  int tracking_frames = 0;
  std::vector<handtrack::HandPose> poses;
  std::vector<double> confidences;
};

/// How a shape case's frames reach the tracker: the clean observation, or (scene.any()) the
/// realistic scene's colour and scene_depth through ObservationBuilder (combined segmentation,
/// the tracker's hand prior, hand_length_mm of the true hand), as runSceneOnce does.
struct ShapeScene {
  std::string key;  ///< "" for the clean frames, else the scene row's key ("all", ...)
  handtrack::synth::SceneOptions scene;
  /// The builder's hand length; set per case to the true hand's (handLengthMm).
  double hand_length_mm = handtrack::ObservationBuilderOptions().hand_length_mm;
};

ShapeRun trackShapeCase(const handtrack::HandModel& true_model,
                        const handtrack::HandModel& track_model, handtrack::Renderer& renderer,
                        int frames, int threads, std::uint64_t seed, const ShapeScene& scene,
                        int keep_step = 0, std::vector<handtrack::Observation>* kept = nullptr) {
  handtrack::synth::SequenceOptions so;
  so.frames = frames;
  so.seed = seed;
  so.scene = scene.scene;
  handtrack::synth::SyntheticSequence sequence(true_model, renderer, so);
  handtrack::TrackerOptions to;
  to.renderer.threads = threads;
  to.seed = seed;
  to.auto_initialize = false;  // the paper's protocol, as the other experiments
  handtrack::Tracker tracker(track_model, to);
  tracker.reset(sequence.groundTruth(0));
  handtrack::ObservationBuilderOptions bo;
  bo.hand_length_mm = scene.hand_length_mm;
  handtrack::ObservationBuilder builder(bo);
  const handtrack::CameraIntrinsics& cam = so.camera;
  handtrack::synth::SyntheticFrame frame;
  handtrack::Observation built;
  ShapeRun run;
  std::vector<double> kp, delta;
  for (int i = 0; i < sequence.size(); ++i) {
    sequence.frame(i, frame);
    const handtrack::Observation* obs = &frame.observation;
    if (scene.scene.any()) {
      const cv::Mat color(cam.height, cam.width, CV_8UC3, frame.color_bgr.data());
      const cv::Mat depth(cam.height, cam.width, CV_32FC1, frame.scene_depth.data());
      builder.build(color, depth, cam, built, tracker.handPrior(), nullptr);
      obs = &built;
    }
    if (kept != nullptr && keep_step > 0 && i % keep_step == 0) kept->push_back(*obs);
    const handtrack::TrackResult r = tracker.track(*obs);
    kp.push_back(handtrack::eval::keypointError(track_model, r.pose, true_model, frame.truth));
    delta.push_back(
        handtrack::eval::phalanxEndpointError(track_model, r.pose, true_model, frame.truth));
    run.poses.push_back(r.pose);
    run.confidences.push_back(r.confidence);
    run.tracking_frames += r.state == handtrack::TrackerState::kTracking ? 1 : 0;
  }
  run.keypoint = handtrack::eval::summarize(kp);
  run.mean_delta = handtrack::eval::summarize(delta).mean;
  run.median_confidence = handtrack::eval::percentile(run.confidences, 0.5);
  run.mean_confidence =
      std::accumulate(run.confidences.begin(), run.confidences.end(), 0.0) / frames;
  return run;
}

// The run of `runs` (seeds seed .. seed + runs − 1) whose mean keypoint error is the median
// (the lower median for an even count); runs[0] is the seed's own run.
const ShapeRun& medianRun(const std::vector<ShapeRun>& runs) {
  std::vector<std::size_t> order(runs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return runs[a].keypoint.mean < runs[b].keypoint.mean;
  });
  return runs[order[(order.size() - 1) / 2]];
}

std::vector<ShapeRun> trackShapeRuns(const handtrack::HandModel& true_model,
                                     const handtrack::HandModel& track_model,
                                     handtrack::Renderer& renderer, int frames, int threads,
                                     std::uint64_t seed, int runs, const ShapeScene& scene,
                                     int keep_step = 0,
                                     std::vector<handtrack::Observation>* kept = nullptr) {
  std::vector<ShapeRun> out;
  out.reserve(static_cast<std::size_t>(runs));
  for (int r = 0; r < runs; ++r) {  // the first run keeps the calibration's observations
    out.push_back(trackShapeCase(true_model, track_model, renderer, frames, threads,
                                 seed + static_cast<std::uint64_t>(r), scene,
                                 r == 0 ? keep_step : 0, r == 0 ? kept : nullptr));
  }
  return out;
}

int runShapeExperiment(const std::vector<double>& scales, int variants, int frames,
                       int calibration_frames, int tracking_runs, int threads, long long seed,
                       const std::string& output, bool no_plot, const std::string& scene_key,
                       bool calibration_only, int passes) {
  namespace ht = handtrack;
  try {
    const auto start = std::chrono::steady_clock::now();
    const std::filesystem::path dir(output);
    std::filesystem::create_directories(dir);
    const std::string runs_path = (dir / "shape.csv").string();
    const std::string calib_path = (dir / "shape_calibration.csv").string();
    const std::string png_path = (dir / "shape.png").string();
    std::ofstream runs_csv(runs_path), calib_csv(calib_path);
    if (!runs_csv)
      throw std::runtime_error("cannot write " + runs_path + ": " + std::strerror(errno));
    if (!calib_csv)
      throw std::runtime_error("cannot write " + calib_path + ": " + std::strerror(errno));
    runs_csv
        << "case,scene,model,frames,run,seed,mean_keypoint_mm,median_keypoint_mm,p90_keypoint_mm,"
           "mean_delta_mm,median_confidence,mean_confidence,tracking_frames\n";
    calib_csv << "case,scene,true_scale,scale,scale_error_pct,thumb_mm,index_mm,middle_mm,ring_mm,"
                 "pinky_mm,thumb_error_mm,index_error_mm,middle_error_mm,ring_error_mm,"
                 "pinky_error_mm,max_finger_error_mm,palm_width_error_mm,"
                 "palm_length_error_mm,calibration_frames,chosen_frames,final_confidence,"
                 "calibration_seconds,passes\n";

    // The cases: uniform scales, then seeded finger-proportion variants (each finger ±15 %).
    std::vector<ShapeCase> cases;
    for (double s : scales) {
      ShapeCase c;
      c.key = "scale" + num(s);
      c.shape.scale = s;
      cases.push_back(c);
    }
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    for (int v = 0; v < variants; ++v) {
      ShapeCase c;
      c.key = "variant" + std::to_string(v + 1);
      for (double& f : c.shape.finger_length) {
        f = 0.85 + 0.30 * static_cast<double>(rng() >> 11) * 0x1.0p-53;
        f = std::round(f * 1000.0) / 1000.0;
      }
      cases.push_back(c);
    }

    ht::RendererOptions ro;
    ro.backend = handtrack::RendererBackend::kCpu;
    ro.threads = threads;
    auto renderer = ht::createRenderer(ro);
    const ht::HandModel default_model;
    const int step = std::max(1, frames / calibration_frames);
    // The frames each hand is seen in: the clean ones and, with --scene, that realistic scene.
    std::vector<ShapeScene> scenes{ShapeScene{}};
    if (!scene_key.empty() && scene_key != "none") {
      const std::vector<SceneRow> rows = sceneRows();
      const auto it = std::find_if(rows.begin(), rows.end(),
                                   [&](const SceneRow& r) { return r.key == scene_key; });
      if (it == rows.end()) {
        throw std::runtime_error("--scene: unknown scene '" + scene_key + "' (none, " +
                                 handtrack_examples::sceneRowKeys() + ")");
      }
      scenes.push_back(ShapeScene{it->key, it->scene});
    }
    std::cerr << kProgram << ": shape, " << cases.size() * scenes.size() << " cases ("
              << cases.size() << " hands x " << scenes.size() << " scenes) x " << frames
              << " frames; calibration on " << calibration_frames << " frames (every " << step
              << "-th); renderer " << renderer->info() << "\n";

    nlohmann::ordered_json results = nlohmann::ordered_json::object();
    bool all_within = true;
    std::vector<double> calib_seconds;
    std::vector<reproduce_plots::ShapeCase> plotted;
    for (const ShapeCase& hand : cases)
      for (ShapeScene scene : scenes) {
        ShapeCase c = hand;
        if (!scene.key.empty()) c.key += "+" + scene.key;
        const ht::HandDescription true_desc = c.shape.apply(ht::HandDescription::defaultRight());
        const ht::HandModel true_model(true_desc);
        // The observation builder's wrist cut is told the true hand's length (the experiment
        // knows it; ObservationBuilderOptions::hand_length_mm).
        scene.hand_length_mm = handtrack::handLengthMm(true_model);
        const std::uint64_t s = static_cast<std::uint64_t>(seed);
        // Calibration frames: every step-th frame, as the default model's first run saw them
        // (the scene's frames as built for that tracker), with that run's poses.
        std::vector<ht::Observation> obs;
        const std::vector<ShapeRun> def_runs =
            trackShapeRuns(true_model, default_model, *renderer, frames, threads, s, tracking_runs,
                           scene, step, &obs);
        const ShapeRun& def0 = def_runs.front();  // the calibration starts from this run's poses
        const ShapeRun& def = medianRun(def_runs);
        if (static_cast<int>(obs.size()) > calibration_frames)
          obs.resize(static_cast<std::size_t>(calibration_frames));
        std::vector<ht::HandPose> poses;
        std::vector<double> conf;
        for (std::size_t k = 0; k < obs.size(); ++k) {
          poses.push_back(def0.poses[k * static_cast<std::size_t>(step)]);
          conf.push_back(def0.confidences[k * static_cast<std::size_t>(step)]);
        }
        ht::ShapeCalibratorOptions co;
        co.renderer.threads = threads;
        co.seed = s;
        co.passes = passes;
        ht::ShapeCalibrator calibrator(co);
        const ht::CalibrationResult cal = calibrator.calibrate(obs, poses, conf);
        const double cal_seconds = cal.seconds;
        calib_seconds.push_back(cal_seconds);
        const ht::HandModel calibrated(cal.description);
        const int model_runs = calibration_only ? 0 : tracking_runs;
        const std::vector<ShapeRun> cal_runs = trackShapeRuns(
            true_model, calibrated, *renderer, frames, threads, s, model_runs, scene);
        const std::vector<ShapeRun> true_runs = trackShapeRuns(
            true_model, true_model, *renderer, frames, threads, s, model_runs, scene);
        const ShapeRun& cr = calibration_only ? def : medianRun(cal_runs);
        const ShapeRun& tr = calibration_only ? def : medianRun(true_runs);

        const ht::ShapeMeasures want = ht::ShapeMeasures::of(true_desc);
        const ht::ShapeMeasures got = cal.measures;
        double max_finger = 0.0;
        std::ostringstream row;
        const std::string scene_name = scene.key.empty() ? "none" : scene.key;
        row << c.key << "," << scene_name << "," << num(want.scale) << "," << fixed(got.scale, 4)
            << "," << fixed(100.0 * (got.scale - want.scale) / want.scale, 2);
        for (double l : got.finger_length_mm) row << "," << fixed(l, 2);
        for (int f = 0; f < ht::kNumFingers; ++f) {
          const double e = got.finger_length_mm[static_cast<std::size_t>(f)] -
                           want.finger_length_mm[static_cast<std::size_t>(f)];
          max_finger = std::max(max_finger, std::abs(e));
          row << "," << fixed(e, 2);
        }
        const double scale_err = 100.0 * (got.scale - want.scale) / want.scale;
        row << "," << fixed(max_finger, 2) << ","
            << fixed(got.palm_width_mm - want.palm_width_mm, 2) << ","
            << fixed(got.palm_length_mm - want.palm_length_mm, 2) << "," << obs.size() << ","
            << cal.frames.size() << "," << fixed(cal.final_confidence, 4) << ","
            << fixed(cal_seconds, 3) << "," << passes;
        calib_csv << row.str() << "\n";
        writeOrThrow(calib_csv, calib_path);
        for (const auto& [name, runs] :
             {std::pair<const char*, const std::vector<ShapeRun>*>{"default", &def_runs},
              {"calibrated", &cal_runs},
              {"true", &true_runs}}) {
          for (std::size_t k = 0; k < runs->size(); ++k) {
            const ShapeRun& r = (*runs)[k];
            runs_csv << c.key << "," << scene_name << "," << name << "," << frames << "," << k
                     << "," << (s + k) << "," << fixed(r.keypoint.mean, 4) << ","
                     << fixed(r.keypoint.median, 4) << "," << fixed(r.keypoint.p90, 4) << ","
                     << fixed(r.mean_delta, 4) << "," << fixed(r.median_confidence, 4) << ","
                     << fixed(r.mean_confidence, 4) << "," << r.tracking_frames << "\n";
          }
        }
        writeOrThrow(runs_csv, runs_path);
        const double gap = cr.keypoint.mean - tr.keypoint.mean;
        const bool within =
            (calibration_only || gap <= 1.5) && max_finger <= 3.0 && std::abs(scale_err) <= 2.0;
        all_within = all_within && within;
        std::cerr << "shape " << c.key << ": keypoint error default " << fixed(def.keypoint.mean, 2)
                  << " / calibrated " << fixed(cr.keypoint.mean, 2) << " / true "
                  << fixed(tr.keypoint.mean, 2) << " mm; scale " << fixed(got.scale, 3) << " ("
                  << fixed(scale_err, 1) << " %), worst finger " << fixed(max_finger, 1)
                  << " mm; confidence " << fixed(def.median_confidence, 2) << " / "
                  << fixed(cr.median_confidence, 2) << " / " << fixed(tr.median_confidence, 2)
                  << "; palm " << fixed(got.palm_width_mm - want.palm_width_mm, 1) << " / "
                  << fixed(got.palm_length_mm - want.palm_length_mm, 1) << " mm; fingers";
        for (int f = 0; f < ht::kNumFingers; ++f)
          std::cerr << " "
                    << fixed(got.finger_length_mm[static_cast<std::size_t>(f)] -
                                 want.finger_length_mm[static_cast<std::size_t>(f)],
                             1);
        std::cerr << "; frames";
        for (const auto& fr : cal.frames) std::cerr << " " << fr.index;
        std::cerr << "; calibration " << fixed(cal_seconds, 2) << " s (" << passes << " pass"
                  << (passes > 1 ? "es" : "") << ")\n";
        nlohmann::ordered_json j;
        j["scene"] = scene_name;
        j["default_mm"] = std::round(def.keypoint.mean * 100.0) / 100.0;
        if (!calibration_only) {
          j["calibrated_mm"] = std::round(cr.keypoint.mean * 100.0) / 100.0;
          j["true_mm"] = std::round(tr.keypoint.mean * 100.0) / 100.0;
        }
        j["scale_error_pct"] = std::round(scale_err * 100.0) / 100.0;
        j["max_finger_error_mm"] = std::round(max_finger * 100.0) / 100.0;
        j["within"] = within;
        results[c.key] = j;
        plotted.push_back({c.key, def.keypoint.mean, cr.keypoint.mean, tr.keypoint.mean});
      }
    runs_csv.close();
    calib_csv.close();
    std::cerr << kProgram << ": wrote " << runs_path << " and " << calib_path << "\n";

    const nlohmann::ordered_json png = plotAndSay(
        no_plot || calibration_only, png_path,
        [&](const std::string& to) { reproduce_plots::shape(plotted, frames, tracking_runs, to); });
    nlohmann::ordered_json j;
    j["experiment"] = "shape";
    j["cases"] = results;
    j["all_within"] = all_within;
    j["median_calibration_seconds"] =
        std::round(ht::eval::percentile(calib_seconds, 0.5) * 1000.0) / 1000.0;
    j["frames"] = frames;
    j["calibration_frames"] = calibration_frames;
    j["tracking_runs"] = tracking_runs;
    j["scene"] = scenes.size() > 1 ? scenes.back().key : "none";
    j["calibration_only"] = calibration_only;
    j["passes"] = passes;
    j["seed"] = seed;
    j["renderer"] = renderer->info();
    j["csv"] = runs_path;
    j["calibration_csv"] = calib_path;
    printJsonLine(j, png, start);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// --- The command line --------------------------------------------------------------------

/// Every option's value; the *_given flags say whether the user gave the option (the
/// experiments' defaults differ).
struct CommandLine {
  std::string experiment;
  int repetitions = 20;
  int frames = 360;
  int threads = 0;
  long long seed = 1;
  std::string particles_text, generations_text;
  std::string distances_text = "500,1000,1500,2000,2500";
  std::string depth_text = "0,5,10,20,30";
  std::string flip_text = "0,0.05,0.1,0.2";
  std::string output = "out/reproduce";
  bool no_plot = false;
  std::string scene_rows_text;
  bool no_wrist_cut = false;
  std::string shape_scales_text = "0.8,0.9,1.1,1.2";
  int shape_variants = 4, calibration_frames = 120, tracking_runs = 3;
  std::string shape_scene;
  bool calibration_only = false;
  int calibration_passes = handtrack::ShapeCalibratorOptions().passes;

  bool repetitions_given = false, particles_given = false, generations_given = false,
       distances_given = false, frames_given = false;
};

/// The options of every experiment, bound to `c`; `given` receives the options whose presence
/// matters, in the order of CommandLine's *_given flags.
void addOptions(CLI::App& app, CommandLine& c, std::array<CLI::Option*, 5>& given) {
  app.add_option("-e,--experiment", c.experiment,
                 "budget (Fig. 2a: error vs particles x generations), distance (Fig. 2b), noise "
                 "(Fig. 2c), viewpoint (Fig. 2d), init (Fig. 4: single-frame estimation), scene "
                 "(realistic synthetic scenes, docs/scenes.md), shape (hands of other shapes, "
                 "docs/calibration.md)")
      ->required();
  given[0] =
      app.add_option("-r,--repetitions", c.repetitions,
                     "Runs per cell, each the whole sequence with another tracker seed (paper: 20; "
                     "scene: default 1)")
          ->capture_default_str();
  given[1] = app.add_option(
      "-p,--particles", c.particles_text,
      "Comma-separated particle counts; budget default 8,16,32,64, others 64 (one value)");
  given[2] =
      app.add_option("-g,--generations", c.generations_text,
                     "Comma-separated generation counts; budget default 5,10,15,20,25,30,40,50, "
                     "others 25 (one value)");
  given[3] =
      app.add_option("--distances", c.distances_text,
                     "distance: comma-separated mean distances, mm (scene: default 500,750,1000)")
          ->capture_default_str();
  app.add_option("--depth-noise", c.depth_text, "noise: comma-separated depth noise sigmas, mm")
      ->capture_default_str();
  app.add_option("--skin-flip", c.flip_text,
                 "noise: comma-separated fractions of pixels whose skin label flips")
      ->capture_default_str();
  given[4] = app.add_option("-f,--frames", c.frames,
                            "Sequence length (the key-pose schedule stretches to it); init: frames "
                            "sampled from the 360-frame sequence (default 45)")
                 ->capture_default_str();
  app.add_option("-o,--output", c.output, "Folder for the CSVs and the plot")
      ->capture_default_str();
  app.add_option("-t,--threads", c.threads, "Renderer worker threads (0 = all cores)")
      ->capture_default_str();
  app.add_option("--seed", c.seed, "Seed of repetition 0; repetition r uses seed + r")
      ->capture_default_str();
  app.add_flag("--no-plot", c.no_plot, "Write the CSVs only");
  app.add_option("--rows", c.scene_rows_text,
                 "scene: comma-separated rows to run (default all: hand_only, forearm_bare, "
                 "forearm_sleeve, body, skin_distractor, background, over_exposure, "
                 "under_exposure, white_balance, kinect_depth, all, all_skin)");
  app.add_flag("--no-wrist-cut", c.no_wrist_cut,
               "scene: leave the forearm in the observation (to measure what the wrist cut gains)");
  app.add_option("--passes", c.calibration_passes,
                 "shape: calibration passes (ShapeCalibratorOptions::passes); each further pass "
                 "tracks the calibration frames again with the last pass's fit and calibrates "
                 "again from those poses")
      ->capture_default_str();
  app.add_option(
      "--scene", c.shape_scene,
      "shape: also run every hand in this realistic scene (a row of the scene "
      "experiment, e.g. all), one more case per hand, frames through ObservationBuilder");
  app.add_flag("--calibration-only", c.calibration_only,
               "shape: calibrate and report the shape's errors only (no tracking with the "
               "calibrated and the true model)");
  app.add_option("--scales", c.shape_scales_text, "shape: comma-separated scales of the true hands")
      ->capture_default_str();
  app.add_option("--variants", c.shape_variants,
                 "shape: seeded random finger-proportion variants (each finger x 0.85..1.15)")
      ->capture_default_str();
  app.add_option("--calibration-frames", c.calibration_frames,
                 "shape: frames the calibration sees: every (frames / N)-th frame, N of them (the "
                 "default: every frame of the sequence, as handtrack_track --calibrate 120)")
      ->capture_default_str();
  app.add_option("--tracking-runs", c.tracking_runs,
                 "shape: tracking runs per hand and model (seeds seed..), the median is reported")
      ->capture_default_str();
}

/// The checks common to the scene and the Fig. 2 experiments; throws UsageError.
void checkRunOptions(int repetitions, const CommandLine& c) {
  if (repetitions <= 0)
    throw UsageError("--repetitions must be positive, got " + std::to_string(repetitions));
  if (c.frames <= 0) throw UsageError("--frames must be positive, got " + std::to_string(c.frames));
  if (c.threads < 0 || c.threads > 1024)
    throw UsageError("--threads must be in [0, 1024], got " + std::to_string(c.threads));
  if (c.seed < 0) throw UsageError("--seed must not be negative, got " + std::to_string(c.seed));
  if (c.output.empty()) throw UsageError("--output must not be empty");
}

/// The scene experiment's arguments from the command line; throws UsageError.
SceneArgs sceneArgs(const CommandLine& c) {
  SceneArgs a;
  a.repetitions = c.repetitions_given ? c.repetitions : 1;
  a.frames = c.frames;
  a.threads = c.threads;
  a.seed = c.seed;
  checkRunOptions(a.repetitions, c);
  const auto p =
      c.particles_given ? parsePositiveInts("--particles", c.particles_text) : std::vector<int>{64};
  const auto g = c.generations_given ? parsePositiveInts("--generations", c.generations_text)
                                     : std::vector<int>{25};
  if (p.size() != 1 || g.size() != 1) {
    throw UsageError(
        "--particles/--generations: the scene experiment takes one value each (a grid is "
        "the budget experiment)");
  }
  a.particles = p[0];
  a.generations = g[0];
  if (c.distances_given)
    a.distances = parseDoubles("--distances", c.distances_text, 200.0, 10000.0);
  if (!c.scene_rows_text.empty()) a.rows = splitList("--rows", c.scene_rows_text);
  a.cut_wrist = !c.no_wrist_cut;
  a.output = c.output;
  a.no_plot = c.no_plot;
  return a;
}

int sceneCommand(const CommandLine& c) {
  SceneArgs a;
  try {
    a = sceneArgs(c);
  } catch (const UsageError& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 2;
  }
  return runSceneExperiment(a);
}

int shapeCommand(const CommandLine& c) {  // issue 14: the user's own hand (docs/calibration.md)
  std::vector<double> scales;
  try {
    scales = parseDoubles("--scales", c.shape_scales_text, 0.5, 2.0);
  } catch (const UsageError& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 2;
  }
  const int shape_frames = c.frames_given ? c.frames : 120;
  if (c.shape_variants < 0 || c.calibration_frames < 1 || c.tracking_runs < 1 || shape_frames < 1 ||
      c.calibration_passes < 1 || c.threads < 0 || c.seed < 0 || c.output.empty()) {
    std::cerr
        << kProgram << ": --variants must be >= 0, --calibration-frames, "
        << "--tracking-runs, --passes and --frames >= 1, --threads and --seed >= 0, --output not "
        << "empty\n";
    return 2;
  }
  return runShapeExperiment(scales, c.shape_variants, shape_frames, c.calibration_frames,
                            c.tracking_runs, c.threads, c.seed, c.output, c.no_plot, c.shape_scene,
                            c.calibration_only, c.calibration_passes);
}

int initCommand(const CommandLine& c) {
  return runInitExperiment(c.repetitions, c.frames_given ? c.frames : 45, c.threads, c.seed,
                           c.output, c.no_plot);
}

// --- The experiments of Fig. 2: budget, distance, noise, viewpoint ------------------------

/// The settings shared by the cells of a Fig. 2 experiment.
struct PaperArgs {
  std::string experiment;
  int repetitions = 20;
  int frames = 360;
  int threads = 0;
  long long seed = 1;
  std::vector<int> particles, generations;
  std::vector<Cell> cells;
  std::string output;
  bool no_plot = false;
};

/// Fig. 2a: one cell per particles x generations.
std::vector<Cell> budgetCells(const Cell& proto, const std::vector<int>& particles,
                              const std::vector<int>& generations) {
  std::vector<Cell> cells;
  for (int p : particles) {
    for (int g : generations) {
      Cell c = proto;
      c.particles = p;
      c.generations = g;
      c.key = std::to_string(p) + "x" + std::to_string(g);
      cells.push_back(c);
    }
  }
  return cells;
}

/// Fig. 2b: one cell per mean distance.
std::vector<Cell> distanceCells(const Cell& proto, const std::string& distances_text) {
  std::vector<Cell> cells;
  for (double d : parseDoubles("--distances", distances_text, 200.0, 10000.0)) {
    Cell c = proto;
    c.sequence.distance_mm = d;
    c.key = num(d);
    cells.push_back(c);
  }
  return cells;
}

/// Fig. 2c: a depth sweep, a skin sweep, and both noises at their largest (no duplicates).
std::vector<Cell> noiseCells(const Cell& proto, const std::string& depth_text,
                             const std::string& flip_text) {
  std::vector<Cell> cells;
  const auto sigmas = parseDoubles("--depth-noise", depth_text, 0.0, 1000.0);
  const auto flips = parseDoubles("--skin-flip", flip_text, 0.0, 1.0);
  auto add = [&](const std::string& series, double sigma, double flip) {
    for (const Cell& c : cells) {
      if (c.sequence.depth_noise_mm == sigma && c.sequence.skin_flip_fraction == flip) return;
    }
    Cell c = proto;
    c.series = series;
    c.sequence.depth_noise_mm = sigma;
    c.sequence.skin_flip_fraction = flip;
    c.key = "sigma" + num(sigma) + "_flip" + num(flip);
    cells.push_back(c);
  };
  for (double s : sigmas) add(s == 0.0 ? "none" : "depth", s, 0.0);
  for (double f : flips) add(f == 0.0 ? "none" : "skin", 0.0, f);
  const double smax = *std::max_element(sigmas.begin(), sigmas.end());
  const double fmax = *std::max_element(flips.begin(), flips.end());
  if (smax > 0.0 && fmax > 0.0) add("both", smax, fmax);
  return cells;
}

/// Fig. 2d: one cell per camera placement of SequenceOptions::paperViewpoints().
std::vector<Cell> viewpointCells(const Cell& proto) {
  std::vector<Cell> cells;
  const auto views = handtrack::synth::SequenceOptions::paperViewpoints();
  for (std::size_t v = 0; v < views.size(); ++v) {
    Cell c = proto;
    c.viewpoint = static_cast<int>(v);
    c.sequence.viewpoint_azimuth_rad = views[v].first;
    c.sequence.viewpoint_elevation_rad = views[v].second;
    c.key = std::to_string(v);
    cells.push_back(c);
  }
  return cells;
}

/// A Fig. 2 experiment's arguments and cells from the command line; throws UsageError (and
/// handtrack::InvalidArgument for a sequence the library rejects).
PaperArgs paperArgs(const CommandLine& c) {
  const std::string& experiment = c.experiment;
  if (experiment != "budget" && experiment != "distance" && experiment != "noise" &&
      experiment != "viewpoint") {
    throw UsageError("--experiment: unknown experiment '" + experiment +
                     "' (budget, distance, noise, viewpoint, init, scene or shape)");
  }
  if (!c.scene_rows_text.empty()) throw UsageError("--rows: only the scene experiment has rows");
  if (c.no_wrist_cut)
    throw UsageError("--no-wrist-cut: only the scene experiment builds observations");
  checkRunOptions(c.repetitions, c);
  PaperArgs a;
  a.experiment = experiment;
  a.repetitions = c.repetitions;
  a.frames = c.frames;
  a.threads = c.threads;
  a.seed = c.seed;
  a.output = c.output;
  a.no_plot = c.no_plot;
  const bool budget = experiment == "budget";
  a.particles = c.particles_given
                    ? parsePositiveInts("--particles", c.particles_text)
                    : (budget ? std::vector<int>{8, 16, 32, 64} : std::vector<int>{64});
  a.generations = c.generations_given ? parsePositiveInts("--generations", c.generations_text)
                                      : (budget ? std::vector<int>{5, 10, 15, 20, 25, 30, 40, 50}
                                                : std::vector<int>{25});
  if (!budget && (a.particles.size() != 1 || a.generations.size() != 1)) {
    throw UsageError("--particles/--generations: the " + experiment +
                     " experiment takes one value each (a grid is the budget experiment)");
  }
  Cell proto;
  proto.particles = a.particles[0];
  proto.generations = a.generations[0];
  proto.sequence.frames = c.frames;
  proto.sequence.distance_mm = 500.0;
  if (budget) {
    a.cells = budgetCells(proto, a.particles, a.generations);
  } else if (experiment == "distance") {
    a.cells = distanceCells(proto, c.distances_text);
  } else if (experiment == "noise") {
    a.cells = noiseCells(proto, c.depth_text, c.flip_text);
  } else {
    a.cells = viewpointCells(proto);
  }
  for (const Cell& cell : a.cells) cell.sequence.validate();
  return a;
}

/// A cell's figures over its repetitions: one row of DIR/<experiment>_summary.csv.
struct CellSummary {
  double median = 0.0, mean = 0.0, min = 0.0, max = 0.0, median_fps = 0.0;
};

/// Runs the repetitions of one cell, appending a row per run to `runs_csv`.
CellSummary runCell(const PaperArgs& a, const Cell& cell, const handtrack::HandModel& model,
                    handtrack::Renderer& frame_renderer, bool live, std::ofstream& runs_csv,
                    const std::string& runs_path) {
  const std::string& experiment = a.experiment;
  const std::string label =
      experiment + " " + (experiment == "budget" ? cell.key : cellLabel(experiment, cell));
  std::vector<double> deltas, fps;
  for (int r = 0; r < a.repetitions; ++r) {
    const std::uint64_t s = static_cast<std::uint64_t>(a.seed) + static_cast<std::uint64_t>(r);
    const std::string run_label =
        label + " rep " + std::to_string(r + 1) + "/" + std::to_string(a.repetitions);
    RunResult res = runOnce(model, frame_renderer, cell, a.threads, s, live, run_label);
    res.repetition = r;
    deltas.push_back(res.mean_delta);
    fps.push_back(res.fps);
    runs_csv << cellColumns(experiment, cell) << "," << r << "," << s << ","
             << fixed(res.mean_delta, 4) << "," << fixed(res.median_delta, 4) << ","
             << fixed(res.p90_delta, 4) << "," << fixed(res.max_delta, 4) << ","
             << fixed(res.fps, 2) << "," << fixed(res.seconds, 3) << "\n";
    writeOrThrow(runs_csv, runs_path);
    std::cerr << run_label << ": delta " << fixed(res.mean_delta, 2) << " mm, " << fixed(res.fps, 1)
              << " fps\n";
  }
  CellSummary m;
  m.median = handtrack::eval::percentile(deltas, 0.5);
  m.mean = std::accumulate(deltas.begin(), deltas.end(), 0.0) / static_cast<double>(deltas.size());
  m.min = *std::min_element(deltas.begin(), deltas.end());
  m.max = *std::max_element(deltas.begin(), deltas.end());
  m.median_fps = handtrack::eval::percentile(fps, 0.5);
  std::cerr << label << ": median delta " << fixed(m.median, 2) << " mm (mean " << fixed(m.mean, 2)
            << ", min " << fixed(m.min, 2) << ", max " << fixed(m.max, 2) << ") over "
            << a.repetitions << " repetitions, " << fixed(m.median_fps, 1) << " fps\n";
  return m;
}

/// The last line on stdout of a Fig. 2 experiment.
nlohmann::ordered_json paperJson(const PaperArgs& a, const std::vector<CellSummary>& summaries,
                                 const std::string& renderer_info, const std::string& runs_path,
                                 const std::string& summary_path) {
  nlohmann::ordered_json medians = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < a.cells.size(); ++k)
    medians[a.cells[k].key] = std::round(summaries[k].median * 1000.0) / 1000.0;
  nlohmann::ordered_json j;
  j["experiment"] = a.experiment;
  j["median_delta_mm"] = medians;
  j["repetitions"] = a.repetitions;
  j["frames"] = a.frames;
  if (a.experiment == "budget") {
    j["particles"] = a.particles;
    j["generations"] = a.generations;
  } else {
    j["particles"] = a.particles[0];
    j["generations"] = a.generations[0];
  }
  if (a.experiment == "viewpoint") {
    nlohmann::ordered_json views = nlohmann::ordered_json::object();
    for (const Cell& c : a.cells) {
      views[c.key] = {
          {"azimuth_deg", std::round(c.sequence.viewpoint_azimuth_rad * 1800.0 / kPi) / 10.0},
          {"elevation_deg", std::round(c.sequence.viewpoint_elevation_rad * 1800.0 / kPi) / 10.0}};
    }
    j["viewpoints"] = views;
  }
  j["seed"] = a.seed;
  j["renderer"] = renderer_info;
  j["csv"] = runs_path;
  j["summary_csv"] = summary_path;
  return j;
}

/// Runs a Fig. 2 experiment: DIR/<experiment>.csv, DIR/<experiment>_summary.csv, the plot and
/// the JSON line.
int runPaperExperiment(const PaperArgs& a) {
  try {
    const auto start = std::chrono::steady_clock::now();
    const std::string& experiment = a.experiment;
    const std::filesystem::path dir(a.output);
    std::filesystem::create_directories(dir);
    const std::string runs_path = (dir / (experiment + ".csv")).string();
    const std::string summary_path = (dir / (experiment + "_summary.csv")).string();
    const std::string png_path = (dir / (experiment + ".png")).string();
    std::ofstream runs_csv(runs_path);
    if (!runs_csv)
      throw std::runtime_error("cannot write " + runs_path + ": " + std::strerror(errno));
    runs_csv << kRunHeader << "\n";
    writeOrThrow(runs_csv, runs_path);

    const handtrack::HandModel model;
    handtrack::RendererOptions ro;
    ro.backend = handtrack::RendererBackend::kCpu;
    ro.threads = a.threads;
    auto frame_renderer = handtrack::createRenderer(ro);
    const bool live = isatty(STDERR_FILENO) != 0;
    std::string renderer_info;
    {
      handtrack::TrackerOptions to;
      to.renderer.threads = a.threads;
      renderer_info = handtrack::Tracker(model, to).renderer().info();
    }
    std::cerr << kProgram << ": " << experiment << ", " << a.cells.size() << " cells x "
              << a.repetitions << " repetitions x " << a.frames
              << " frames; tracker renderer: " << renderer_info << "\n";

    std::vector<CellSummary> summaries;
    std::ostringstream summary_text;
    summary_text << kSummaryHeader << "\n";
    for (const Cell& cell : a.cells) {
      const CellSummary m = runCell(a, cell, model, *frame_renderer, live, runs_csv, runs_path);
      summaries.push_back(m);
      summary_text << cellColumns(experiment, cell) << "," << a.repetitions << ","
                   << fixed(m.median, 4) << "," << fixed(m.mean, 4) << "," << fixed(m.min, 4) << ","
                   << fixed(m.max, 4) << "," << fixed(m.median_fps, 2) << "\n";
    }
    runs_csv.close();
    writeTextFile(summary_path, summary_text.str());
    std::cerr << kProgram << ": wrote " << runs_path << " and " << summary_path << "\n";

    const nlohmann::ordered_json png = plotAndSay(a.no_plot, png_path, [&](const std::string& to) {
      std::vector<reproduce_plots::PaperCell> plotted;
      for (std::size_t k = 0; k < a.cells.size(); ++k) {
        const Cell& c = a.cells[k];
        plotted.push_back({c.key, c.series, c.particles, c.generations, a.repetitions,
                           c.sequence.frames, c.viewpoint, c.sequence.distance_mm,
                           c.sequence.depth_noise_mm, c.sequence.skin_flip_fraction,
                           c.sequence.viewpoint_azimuth_rad * 180.0 / kPi,
                           c.sequence.viewpoint_elevation_rad * 180.0 / kPi, summaries[k].median,
                           summaries[k].min, summaries[k].max});
      }
      reproduce_plots::paper(experiment, plotted, to);
    });
    nlohmann::ordered_json j = paperJson(a, summaries, renderer_info, runs_path, summary_path);
    printJsonLine(j, png, start);
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int paperCommand(const CommandLine& c) {
  PaperArgs a;
  try {
    a = paperArgs(c);
  } catch (const UsageError& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 2;
  } catch (const handtrack::InvalidArgument& e) {
    std::cerr << kProgram << ": " << e.what() << "\n";
    return 2;
  }
  return runPaperExperiment(a);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Reproduce the quantitative evaluation of Oikonomidis et al. (BMVC 2011, Sec. 3, Fig. 2) on "
      "the synthetic sequence: writes DIR/<experiment>.csv (one row per run), "
      "DIR/<experiment>_summary.csv (one row per cell), DIR/<experiment>.png, and prints one "
      "last line of JSON with the median error per cell"};
  CommandLine c;
  std::array<CLI::Option*, 5> given{};
  addOptions(app, c, given);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << kProgram << ": " << e.what() << " (see --help)\n";
    return 2;
  }
  c.repetitions_given = given[0]->count() > 0;
  c.particles_given = given[1]->count() > 0;
  c.generations_given = given[2]->count() > 0;
  c.distances_given = given[3]->count() > 0;
  c.frames_given = given[4]->count() > 0;

  if (c.experiment == "scene") return sceneCommand(c);
  if (c.experiment == "shape") return shapeCommand(c);
  if (c.experiment == "init") return initCommand(c);
  return paperCommand(c);
}
