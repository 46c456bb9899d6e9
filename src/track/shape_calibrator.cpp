#include <handtrack/errors.hpp>
#include <handtrack/pso_optimizer.hpp>
#include <handtrack/shape_calibrator.hpp>
#include <handtrack/tracker.hpp>

#include "core/option_error.hpp"

#include "solve/swarm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

namespace handtrack {

namespace {

const char* const kFingerNames[kNumFingers] = {"thumb", "index", "middle", "ring", "pinky"};

// Names of the vector form's entries.
std::string parameterName(int i) {
  if (i == 0) return "scale";
  if (i == 1) return "palm_width";
  if (i == 2) return "palm_length";
  if (i < 8) return std::string(kFingerNames[i - 3]) + "_length";
  return "thickness";
}

// Depth sensors lose readings at the hand's outline (a structured-light sensor drops about
// half of its edge pixels: mixed pixels between the hand and what lies behind), and where the
// segmentation keeps only pixels with a reading the silhouette loses them too: a model that
// covers them pays d_M, so a calibration shrinks every radius (and with them the scale) by about
// half a pixel per side. A morphological closing of the hand's pixels (those with a reading)
// with a 3 × 3 square (cv::morphologyEx) restores such an outline: the dilation bridges the dropped
// pixels between the kept ones, the erosion takes the outline back to where it was. A straight or
// convex outline does not move (a half-plane is closed), only concavities narrower than 3 pixels
// fill. Each pixel the closing adds becomes skin with the mean depth of its 8-neighbours that have
// a reading. Within the ROI and 2 pixels around it; `fill` gets the pixels and their depths.
using PixelFills = std::vector<std::pair<std::size_t, float>>;
void closeOutline(const Observation& obs, PixelFills& fill) {
  fill.clear();
  const int w = obs.camera.width, h = obs.camera.height;
  const int x0 = std::max(0, obs.roi.x - 2), y0 = std::max(0, obs.roi.y - 2);
  const int x1 = std::min(w, obs.roi.x + obs.roi.width + 2);
  const int y1 = std::min(h, obs.roi.y + obs.roi.height + 2);
  const int bw = x1 - x0, bh = y1 - y0;
  if (bw <= 0 || bh <= 0) return;
  auto at = [&](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
  };
  cv::Mat hand(bh, bw, CV_8UC1), closed;
  for (int y = y0; y < y1; ++y) {
    auto* row = hand.ptr<std::uint8_t>(y - y0);
    for (int x = x0; x < x1; ++x) row[x - x0] = obs.depth[at(x, y)] > 0.0F ? 1 : 0;
  }
  // Outside the box counts as not the hand, for the dilation and the erosion alike.
  cv::morphologyEx(hand, closed, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8UC1), cv::Point(-1, -1),
                   1, cv::BORDER_CONSTANT, cv::Scalar(0));
  for (int y = y0; y < y1; ++y) {
    const auto* kept = hand.ptr<std::uint8_t>(y - y0);
    const auto* both = closed.ptr<std::uint8_t>(y - y0);
    for (int x = x0; x < x1; ++x) {
      if (kept[x - x0] != 0 || both[x - x0] == 0) continue;
      double sum = 0.0;
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const float d = obs.depth[at(xx, yy)];
          if (d > 0.0F) {
            sum += static_cast<double>(d);
            ++n;
          }
        }
      }
      if (n > 0) fill.emplace_back(at(x, y), static_cast<float>(sum / n));
    }
  }
}

}  // namespace

int ShapeParameters::dimension(bool thickness) { return thickness ? 9 : 8; }

namespace {

// Every factor in parameterName()'s order (scale, palm, fingers, thickness), without allocating:
// apply() checks them for every hypothesis of a calibration, on the renderer's workers.
std::array<double, 9> allFactors(const ShapeParameters& s) {
  std::array<double, 9> v{s.scale, s.palm_width, s.palm_length};
  for (int f = 0; f < kNumFingers; ++f)
    v[static_cast<std::size_t>(3 + f)] = s.finger_length[static_cast<std::size_t>(f)];
  v[8] = s.thickness;
  return v;
}

}  // namespace

std::vector<double> ShapeParameters::toVector(bool with_thickness) const {
  const std::array<double, 9> all = allFactors(*this);
  return {all.begin(), all.begin() + dimension(with_thickness)};
}

ShapeParameters ShapeParameters::fromVector(const double* v, bool with_thickness) {
  ShapeParameters s;
  s.scale = v[0];
  s.palm_width = v[1];
  s.palm_length = v[2];
  for (int f = 0; f < kNumFingers; ++f) s.finger_length[static_cast<std::size_t>(f)] = v[3 + f];
  s.thickness = with_thickness ? v[8] : 1.0;
  return s;
}

HandDescription ShapeParameters::apply(const HandDescription& base) const {
  const std::array<double, 9> v = allFactors(*this);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || v[i] <= 0.0) {
      std::ostringstream m;
      m << "ShapeParameters::apply: " << parameterName(static_cast<int>(i))
        << " must be finite and > 0, got " << v[i];
      throw InvalidArgument(m.str());
    }
  }
  HandDescription d = base;
  d.scale = base.scale * scale;
  d.palm.half_width *= palm_width;
  d.palm.half_thickness *= thickness;
  d.palm.length *= palm_length;
  d.palm.cap_length *= palm_length;
  d.palm.wrist[1] *= palm_length;
  for (int f = 0; f < kNumFingers; ++f) {
    FingerDescription& fd = d.fingers[static_cast<std::size_t>(f)];
    fd.base[0] *= palm_width;
    fd.base[1] *= palm_length;
    for (double& l : fd.lengths) l *= finger_length[static_cast<std::size_t>(f)];
    for (double& r : fd.radii) r *= thickness;
  }
  d.validate();
  return d;
}

ShapeMeasures ShapeMeasures::of(const HandDescription& d) {
  ShapeMeasures m;
  m.scale = d.scale;
  for (int f = 0; f < kNumFingers; ++f) {
    const auto& l = d.fingers[static_cast<std::size_t>(f)].lengths;
    m.finger_length_mm[static_cast<std::size_t>(f)] = (l[0] + l[1] + l[2]) * d.scale;
  }
  m.palm_width_mm = 2.0 * d.palm.half_width * d.scale;
  m.palm_length_mm = (d.palm.length + 2.0 * d.palm.cap_length) * d.scale;
  return m;
}

void ShapeCalibratorOptions::validate() const {
  auto fail = [](const std::string& field, double value, const char* need) {
    detail::failOption("ShapeCalibratorOptions", field, need, value);
  };
  base.validate();
  auto range = [&](const char* name, double lo, double hi) {
    if (!std::isfinite(lo) || lo <= 0.0 || lo > 1.0)
      fail(std::string("bounds.") + name + "_lower", lo, "finite, > 0 and <= 1");
    if (!std::isfinite(hi) || hi < 1.0 || hi > 3.0)
      fail(std::string("bounds.") + name + "_upper", hi, "finite and in [1, 3]");
  };
  range("scale", bounds.scale_lower, bounds.scale_upper);
  range("palm", bounds.palm_lower, bounds.palm_upper);
  range("finger", bounds.finger_lower, bounds.finger_upper);
  range("thickness", bounds.thickness_lower, bounds.thickness_upper);
  if (min_frames < 1) fail("min_frames", min_frames, ">= 1");
  if (max_frames < min_frames) fail("max_frames", max_frames, ">= min_frames");
  if (!(min_confidence >= 0.0 && min_confidence < 1.0))
    fail("min_confidence", min_confidence, "in [0, 1)");
  if (!(candidate_fraction > 0.0 && candidate_fraction <= 1.0))
    fail("candidate_fraction", candidate_fraction, "in (0, 1]");
  if (!std::isfinite(candidate_area_exponent) || candidate_area_exponent < 0.0)
    fail("candidate_area_exponent", candidate_area_exponent, "finite and >= 0");
  if (rounds < 1) fail("rounds", rounds, ">= 1");
  if (passes < 1) fail("passes", passes, ">= 1");
  if (!std::isfinite(dip_pip_tolerance) || dip_pip_tolerance < 0.0)
    fail("dip_pip_tolerance", dip_pip_tolerance, "finite and >= 0");
  if (pose_particles < 1) fail("pose_particles", pose_particles, ">= 1");
  if (pose_generations < 1) fail("pose_generations", pose_generations, ">= 1");
  if (final_pose_generations < 1) fail("final_pose_generations", final_pose_generations, ">= 1");
  if (shape_particles < 1) fail("shape_particles", shape_particles, ">= 1");
  if (shape_generations < 1) fail("shape_generations", shape_generations, ">= 1");
  if (!std::isfinite(prior_weight) || prior_weight < 0.0)
    fail("prior_weight", prior_weight, "finite and >= 0");
  for (const auto& [name, sigma] :
       {std::pair<const char*, double>{"palm_prior_sigma", palm_prior_sigma},
        {"finger_prior_sigma", finger_prior_sigma},
        {"thickness_prior_sigma", thickness_prior_sigma}}) {
    if (!std::isfinite(sigma) || sigma <= 0.0) fail(name, sigma, "finite and > 0");
  }
  if (!std::isfinite(dip_pip_coupling) || dip_pip_coupling < 0.0)
    fail("dip_pip_coupling", dip_pip_coupling, "finite and >= 0");
  if (!std::isfinite(shape_sigma) || shape_sigma <= 0.0)
    fail("shape_sigma", shape_sigma, "finite and > 0");
  if (tile_size < 8 || tile_size > 1024) fail("tile_size", tile_size, "in [8, 1024]");
  renderer.validate();
  objective.validate();
}

std::string CalibrationResult::briefReport() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "shape: scale " << shape.scale << ", palm width x" << shape.palm_width << ", length x"
    << shape.palm_length << ", fingers x";
  for (int f = 0; f < kNumFingers; ++f)
    s << (f ? "/" : "") << shape.finger_length[static_cast<std::size_t>(f)];
  s << " (thumb..pinky), thickness x" << shape.thickness << "\n";
  s.precision(1);
  s << "measures: fingers";
  for (int f = 0; f < kNumFingers; ++f)
    s << (f ? "/" : " ") << measures.finger_length_mm[static_cast<std::size_t>(f)];
  s << " mm, palm " << measures.palm_width_mm << " x " << measures.palm_length_mm << " mm\n";
  s.precision(3);
  s << "fit over " << frames.size() << " chosen of " << usable_frames
    << " usable frames: confidence " << initial_confidence << " -> " << final_confidence
    << ", energy " << initial_energy << " -> " << final_energy << "\n";
  s << "bounds reached: ";
  if (at_bound.empty()) s << "none";
  for (std::size_t i = 0; i < at_bound.size(); ++i) s << (i ? ", " : "") << at_bound[i];
  s.precision(2);
  s << "; " << evaluations << " hypotheses, " << seconds << " s";
  if (!frames.empty() && final_confidence < initial_confidence) {
    s.precision(3);
    s << "\nwarning: the fit scores lower on its chosen frames than the base model did on the "
         "first pass's (confidence "
      << initial_confidence << " -> " << final_confidence
      << "); the frames may be too few, or too far apart for the passes' re-tracking: look at "
         "the overlays, or calibrate on more consecutive frames";
  }
  return s.str();
}

namespace {

// The joint searches' hypotheses (27 pose parameters, then the shape factors, `dimension`
// doubles each): each one's HandModel is built from its own shape and posed in produce(), on
// the renderer's worker that renders it (a model and its pose cost about 0.8 µs, which on the
// calling thread left the CPU backend's other workers waiting; BM_ShapedModelBuild).
class ShapedPoser final : public InstanceSource {
 public:
  ShapedPoser(const double* x, std::size_t dimension, int pose_dimension, bool thickness,
              const HandDescription& base, const std::vector<HandPose>& poses)
      : x_(x),
        dimension_(dimension),
        pose_dimension_(static_cast<std::size_t>(pose_dimension)),
        thickness_(thickness),
        base_(base),
        poses_(poses) {}
  void produce(std::size_t h, PrimitiveInstance* out) const override {
    const HandModel model(
        ShapeParameters::fromVector(x_ + h * dimension_ + pose_dimension_, thickness_)
            .apply(base_));
    model.computePrimitives(&poses_[h], 1, out);
  }

 private:
  const double* x_;
  std::size_t dimension_, pose_dimension_;
  bool thickness_;
  const HandDescription& base_;
  const std::vector<HandPose>& poses_;
};

// The shape search's hypotheses on one frame: every shape's model in that frame's pose.
class PosedModels final : public InstanceSource {
 public:
  PosedModels(const std::vector<std::optional<HandModel>>& models, const HandPose& pose)
      : models_(models), pose_(pose) {}
  void produce(std::size_t h, PrimitiveInstance* out) const override {
    models_[h]->computePrimitives(&pose_, 1, out);
  }

 private:
  const std::vector<std::optional<HandModel>>& models_;
  const HandPose& pose_;
};

}  // namespace

struct ShapeCalibrator::Impl {
  ShapeCalibratorOptions options;
  std::unique_ptr<Renderer> renderer;
  HandModel base_model;
  // The pass being run: its base (options.base for the first pass, the last pass's fit after
  // that), the model of it, and that base's factors relative to options.base (all 1 in the first
  // pass): the bounds are those of the composed factors; the prior is centred on the pass's base.
  HandDescription pass_base;
  HandModel pass_model;
  std::vector<double> center;
  // ShapeCalibratorOptions::close_outline: per frame, the pixels the closing fills; view() gives
  // a frame with them filled (one frame at a time, in `scratch`: the frames are not copied).
  std::vector<PixelFills> fills;
  Observation scratch;
  // Per frame, what every pass reads (prepare()): the tile of the closed frame (empty without a
  // ROI), whether it shows a hand (>= 20 skin or depth pixels) and its silhouette's area.
  struct PreparedFrame {
    ObservationTile tile;
    bool hand = false;
    long long area = 0;
  };
  std::vector<PreparedFrame> prepared;
  PSOOptimizer pose_pso;
  PSOOptimizer shape_pso;
  std::int64_t evaluations = 0;
  // setProgress()'s callback, and what report() measures against: the hypotheses planned for
  // the calibration under way (begin()) and those of the steps done so far.
  std::function<void(const CalibrationProgress&)> progress;
  std::chrono::steady_clock::time_point started;
  double planned = 1.0, done = 0.0;
  int pass_now = 1;

  explicit Impl(const ShapeCalibratorOptions& o)
      : options((o.validate(), o)),
        renderer(createRenderer(options.renderer)),
        base_model(options.base),
        pass_base(options.base),
        pass_model(options.base),
        center(ShapeParameters().toVector(options.fit_thickness)),
        pose_pso(poseOptions(options)),
        shape_pso(shapeOptions(options)) {}

  static PSOOptions poseOptions(const ShapeCalibratorOptions& o) {
    PSOOptions p;
    p.particles = o.pose_particles;
    p.generations = o.pose_generations;
    p.seed = o.seed;
    for (int i = HandPose::kFirstFingerAngle; i < HandPose::kNumParameters; ++i)
      p.randomized_dimensions.push_back(i);
    return p;
  }
  static PSOOptions shapeOptions(const ShapeCalibratorOptions& o) {
    PSOOptions p;
    p.particles = o.shape_particles;
    p.generations = o.shape_generations;
    p.seed = o.seed;
    return p;
  }

  int dim() const { return ShapeParameters::dimension(options.fit_thickness); }

  // The tracker that gives the frames' poses: the calibration's search budget with the shape
  // held, tile, renderer and objective.
  TrackerOptions trackerOptions(std::uint64_t seed) const {
    TrackerOptions to;
    to.particles = options.pose_particles;
    to.generations = options.final_pose_generations;
    to.tile_size = options.tile_size;
    to.renderer = options.renderer;
    to.objective = options.objective;
    to.seed = seed;
    return to;
  }

  // The hypotheses of one frame tracked, of one frame's joint search with `generations`, and of
  // a shape search over k frames.
  double trackWork() const {
    return static_cast<double>(options.pose_particles) * options.final_pose_generations;
  }
  double jointWork(int generations) const {
    return static_cast<double>(options.pose_particles) * generations;
  }
  double shapeWork(int k) const {
    return static_cast<double>(options.shape_particles) * options.shape_generations * k;
  }
  // A calibration of n frames starts (tracked_first: calibrate(frames) tracks them first). The
  // plan takes the most frames the choice can keep (runPass: at most max_frames of the
  // candidates, the better-fitting candidate_fraction of the usable frames but min_frames), so
  // that the fraction done never passes 1 before the end.
  void begin(std::chrono::steady_clock::time_point t0, int n, bool tracked_first) {
    started = t0;
    done = 0.0;
    pass_now = 1;
    const int keep = std::max(
        options.min_frames,
        static_cast<int>(std::ceil(options.candidate_fraction * static_cast<double>(n) - 1e-9)));
    const int k = std::min({options.max_frames, n, keep});
    const double pass = options.rounds * (k * jointWork(options.pose_generations) + shapeWork(k)) +
                        k * jointWork(options.final_pose_generations);
    planned = options.passes * pass +
              (options.passes - 1 + (tracked_first ? 1 : 0)) * static_cast<double>(n) * trackWork();
    planned = std::max(planned, 1.0);
  }
  // A step of `work` hypotheses is done; tells the callback, if any.
  void report(CalibrationProgress::Stage stage, int step, int steps, double work) {
    done += work;
    if (!progress) return;
    CalibrationProgress p;
    p.pass = pass_now;
    p.passes = options.passes;
    p.stage = stage;
    p.step = step;
    p.steps = steps;
    const bool last =
        stage == CalibrationProgress::Stage::kFinal && pass_now == options.passes && step == steps;
    p.fraction = last ? 1.0 : std::min(done / planned, 0.999);
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    progress(p);
  }

  // One pose scored on one tile with `objective`, counted in `evaluations`.
  EnergyTerms evaluateOne(Objective& objective, const ObservationTile& tile, const HandPose& pose) {
    objective.setObservation(tile);
    EnergyTerms terms;
    objective.evaluateTerms(&pose, 1, &terms);
    ++evaluations;
    return terms;
  }

  // One frame tracked in order (trackCalibrationFrame), counted in `evaluations`. `poor`, if
  // given, says whether the followed fit was poor (whichever fit is returned).
  TrackResult trackFrame(Tracker& tracker, const Observation& frame, bool* poor = nullptr) {
    FrameTrack t = trackCalibrationFrame(tracker, frame);
    evaluations += t.evaluations;
    if (poor != nullptr) *poor = t.poor_followed_fit;
    return std::move(t.result);
  }

  // The fills, then each frame's tile, hand check and area, once for all passes.
  void prepare(const std::vector<Observation>& frames) {
    fills.assign(frames.size(), {});
    prepared.assign(frames.size(), {});
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Observation& o = frames[i];
      if (o.roi.width <= 0 || o.roi.height <= 0) {
        o.camera.validate();
        continue;
      }
      o.validate();
      if (options.close_outline) closeOutline(o, fills[i]);
      const Observation& closed = view(frames, i);
      PreparedFrame& f = prepared[i];
      // Area-weighted: makeTile()'s tie rule widens the silhouette (observation.hpp).
      f.tile = makeCoverageTile(closed, options.tile_size, options.tile_size);
      int skin = 0, depth = 0;
      for (std::size_t p = 0; p < f.tile.skin.size(); ++p) {
        skin += f.tile.skin[p] != 0;
        depth += f.tile.depth[p] > 0.0F;
      }
      f.hand = skin >= 20 || depth >= 20;
      for (unsigned char p : closed.skin) f.area += p != 0;
    }
  }
  const Observation& view(const std::vector<Observation>& frames, std::size_t i) {
    if (fills.size() != frames.size() || fills[i].empty()) return frames[i];
    scratch = frames[i];
    for (const auto& [p, d] : fills[i]) {
      scratch.depth[p] = d;
      scratch.skin[p] = 1;
    }
    return scratch;
  }

  void shapeBox(Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
    const ShapeBounds& b = options.bounds;
    lower.resize(dim());
    upper.resize(dim());
    // (divided by the pass's centre below: the bounds hold for the composed factors)
    lower[0] = b.scale_lower;
    upper[0] = b.scale_upper;
    for (int i = 1; i < 3; ++i) {
      lower[i] = b.palm_lower;
      upper[i] = b.palm_upper;
    }
    for (int i = 3; i < 8; ++i) {
      lower[i] = b.finger_lower;
      upper[i] = b.finger_upper;
    }
    if (options.fit_thickness) {
      lower[8] = b.thickness_lower;
      upper[8] = b.thickness_upper;
    }
    for (int i = 0; i < dim(); ++i) {
      lower[i] /= center[static_cast<std::size_t>(i)];
      upper[i] /= center[static_cast<std::size_t>(i)];
    }
  }

  // The anatomical DIP–PIP coupling of the four fingers as a soft penalty (see the options).
  double coupling(const HandPose& pose) const {
    if (options.dip_pip_coupling == 0.0) return 0.0;
    double sum = 0.0;
    for (int f = 1; f < kNumFingers; ++f) {
      const double pip = pose.angle(static_cast<Finger>(f), FingerAngle::kMiddleFlexion);
      const double dip = pose.angle(static_cast<Finger>(f), FingerAngle::kDistalFlexion);
      const double d =
          std::max(0.0, std::abs(dip - 2.0 / 3.0 * pip) - options.dip_pip_tolerance) / 0.25;
      sum += d * d;
    }
    return options.dip_pip_coupling * sum;
  }

  // The prior of this pass's relative factors, centred on the pass's base.
  double prior(const double* v) const {
    double sum = 0.0;
    for (int i = 1; i < dim(); ++i) {
      const double sigma = i < 3   ? options.palm_prior_sigma
                           : i < 8 ? options.finger_prior_sigma
                                   : options.thickness_prior_sigma;
      const double d = (v[i] - 1.0) / sigma;
      sum += d * d;
    }
    return options.prior_weight * sum;
  }

  CalibrationResult run(const std::vector<Observation>& frames, std::vector<HandPose> poses,
                        std::vector<double> confidences, std::int64_t tracking_evaluations,
                        std::chrono::steady_clock::time_point t0);
  // One pass from these poses, with pass_base / pass_model / center set; the result's shape is
  // relative to pass_base.
  CalibrationResult runPass(const std::vector<Observation>& frames,
                            const std::vector<HandPose>& poses,
                            const std::vector<double>& confidences);
};

ShapeCalibrator::ShapeCalibrator(const ShapeCalibratorOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
ShapeCalibrator::~ShapeCalibrator() = default;
ShapeCalibrator::ShapeCalibrator(ShapeCalibrator&&) noexcept = default;
ShapeCalibrator& ShapeCalibrator::operator=(ShapeCalibrator&&) noexcept = default;
const ShapeCalibratorOptions& ShapeCalibrator::options() const { return impl_->options; }

FrameTrack trackCalibrationFrame(Tracker& tracker, const Observation& frame,
                                 const std::function<const Observation&()>& fresh) {
  FrameTrack t;
  t.result = tracker.track(frame);
  t.evaluations = t.result.evaluations;
  const TrackerState state = t.result.state;
  const bool followed = state == TrackerState::kTracking || state == TrackerState::kLost;
  t.poor_followed_fit = followed && t.result.confidence < tracker.options().lost_confidence;
  if (!t.poor_followed_fit) return t;
  const HandPose followed_pose = t.result.pose;
  tracker.reset();
  TrackResult again = tracker.track(fresh ? fresh() : frame);
  t.evaluations += again.evaluations;
  if (again.state != TrackerState::kNoHand && again.confidence > t.result.confidence) {
    t.result = std::move(again);
    t.reinitialised = true;
  } else if (state == TrackerState::kLost) {
    tracker.reset();  // the next frame initialises, as it would have
  } else {
    tracker.reset(followed_pose);  // go on from the followed fit, as without this
  }
  return t;
}

CalibrationResult ShapeCalibrator::calibrate(const std::vector<Observation>& frames) {
  const auto t0 = std::chrono::steady_clock::now();
  const ShapeCalibratorOptions& o = impl_->options;
  if (frames.empty()) {
    throw RuntimeError("ShapeCalibrator::calibrate: no frames given; calibration needs at least " +
                       std::to_string(o.min_frames) + " frames that show the hand");
  }
  Tracker tracker(impl_->base_model, impl_->trackerOptions(o.seed));
  std::vector<HandPose> poses;
  std::vector<double> confidences;
  impl_->prepare(frames);
  impl_->evaluations = 0;
  const int n = static_cast<int>(frames.size());
  impl_->begin(t0, n, true);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const TrackResult r = impl_->trackFrame(tracker, impl_->view(frames, i));
    poses.push_back(r.pose);
    confidences.push_back(r.state == TrackerState::kNoHand ? -1.0 : r.confidence);
    impl_->report(CalibrationProgress::Stage::kTracking, static_cast<int>(i) + 1, n,
                  impl_->trackWork());
  }
  return impl_->run(frames, std::move(poses), std::move(confidences), impl_->evaluations, t0);
}

CalibrationResult ShapeCalibrator::calibrate(const std::vector<Observation>& frames,
                                             const std::vector<HandPose>& poses,
                                             const std::vector<double>& confidences) {
  const auto t0 = std::chrono::steady_clock::now();
  if (poses.size() != frames.size()) {
    throw InvalidArgument("ShapeCalibrator::calibrate: poses must hold one pose per frame: " +
                          std::to_string(frames.size()) + " frames, " +
                          std::to_string(poses.size()) + " poses");
  }
  if (!confidences.empty() && confidences.size() != frames.size()) {
    throw InvalidArgument(
        "ShapeCalibrator::calibrate: confidences must be empty or hold one value per frame: " +
        std::to_string(frames.size()) + " frames, " + std::to_string(confidences.size()) +
        " confidences");
  }
  for (const auto& pose : poses) pose.validate();
  impl_->prepare(frames);
  impl_->begin(t0, static_cast<int>(frames.size()), false);
  return impl_->run(frames, poses, confidences, 0, t0);
}

void ShapeCalibrator::setProgress(std::function<void(const CalibrationProgress&)> callback) {
  impl_->progress = std::move(callback);
}

CalibrationResult ShapeCalibrator::Impl::runPass(const std::vector<Observation>& frames,
                                                 const std::vector<HandPose>& poses,
                                                 const std::vector<double>& confidences) {
  const int n = static_cast<int>(frames.size());
  if (n == 0) {
    throw RuntimeError("ShapeCalibrator::calibrate: no frames given; calibration needs at least " +
                       std::to_string(options.min_frames) + " frames that show the hand");
  }

  // Usable frames: a hand in the tile and, where known, a fit reaching min_confidence.
  Objective base_objective(pass_model, *renderer, options.objective);
  std::vector<int> usable, candidates;
  std::vector<double> usableConfidence(static_cast<std::size_t>(n), 0.0);
  std::vector<long long> area(static_cast<std::size_t>(n), 0);
  auto tileOf = [this](int i) -> const ObservationTile& {
    return prepared[static_cast<std::size_t>(i)].tile;
  };
  int with_hand = 0;
  for (int i = 0; i < n; ++i) {
    if (!prepared[static_cast<std::size_t>(i)].hand) continue;
    const ObservationTile& tile = tileOf(i);
    ++with_hand;
    double c = 0.0;
    if (confidences.empty()) {
      const HandPose p = pass_model.clamp(detail::normalised(poses[static_cast<std::size_t>(i)]));
      c = base_objective.confidence(evaluateOne(base_objective, tile, p));
    } else {
      c = confidences[static_cast<std::size_t>(i)];
    }
    usableConfidence[static_cast<std::size_t>(i)] = c;
    if (c < options.min_confidence) continue;
    area[static_cast<std::size_t>(i)] = prepared[static_cast<std::size_t>(i)].area;
    usable.push_back(i);
  }
  if (with_hand == 0) {
    throw RuntimeError("ShapeCalibrator::calibrate: no hand in any of the " + std::to_string(n) +
                       " frames (no tile reached 20 skin or depth pixels); check the "
                       "segmentation (handtrack_segment) and that the hand is in view");
  }
  if (static_cast<int>(usable.size()) < options.min_frames) {
    std::ostringstream m;
    m << "ShapeCalibrator::calibrate: " << usable.size() << " of " << n
      << " frames show a hand fitted with confidence >= " << options.min_confidence << " ("
      << with_hand << " show a hand); at least " << options.min_frames
      << " are needed (ShapeCalibratorOptions::min_frames): give more frames that show the hand";
    throw RuntimeError(m.str());
  }

  // Frame choice: the largest silhouette first, then farthest-point sampling over the poses.
  auto feature = [&](int i) {
    const HandPose& p = poses[static_cast<std::size_t>(i)];
    Eigen::VectorXd f(23);
    for (int a = 0; a < 20; ++a) f[a] = p[HandPose::kFirstFingerAngle + a];
    const Eigen::Vector3d normal = p.orientation().normalized() * Eigen::Vector3d::UnitZ();
    f.tail<3>() = normal;
    return f;
  };
  // Only the better-fitting half of the usable frames (at least min_frames) is a candidate: an
  // unusual pose of the initial fit is more often a tracking failure than an informative pose.
  std::vector<double> fit(static_cast<std::size_t>(n), 0.0);
  long long max_area = 1;
  for (int i : usable) max_area = std::max(max_area, area[static_cast<std::size_t>(i)]);
  for (int i : usable) {
    const std::size_t ii = static_cast<std::size_t>(i);
    fit[ii] = usableConfidence[ii];
    if (options.candidate_area_exponent > 0.0) {
      fit[ii] *= std::pow(static_cast<double>(area[ii]) / static_cast<double>(max_area),
                          options.candidate_area_exponent);
    }
  }
  {
    std::vector<int> by_fit = usable;
    std::stable_sort(by_fit.begin(), by_fit.end(), [&](int a, int b) {
      return fit[static_cast<std::size_t>(a)] > fit[static_cast<std::size_t>(b)];
    });
    const std::size_t keep = std::max<std::size_t>(
        static_cast<std::size_t>(options.min_frames),
        static_cast<std::size_t>(
            std::ceil(options.candidate_fraction * static_cast<double>(by_fit.size()) - 1e-9)));
    by_fit.resize(std::min(keep, by_fit.size()));
    std::sort(by_fit.begin(), by_fit.end());
    candidates = by_fit;
  }
  // Among the candidates (never empty: at least min_frames >= 1 usable frames).
  std::vector<int> chosen;
  if (!candidates.empty()) {
    int first = candidates.front();
    for (int i : candidates)
      if (area[static_cast<std::size_t>(i)] > area[static_cast<std::size_t>(first)]) first = i;
    chosen.push_back(first);
    std::vector<double> dist(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
    const int want = std::min<int>(options.max_frames, static_cast<int>(candidates.size()));
    while (static_cast<int>(chosen.size()) < want) {
      const Eigen::VectorXd last = feature(chosen.back());
      int best = -1;
      for (int i : candidates) {
        double& d = dist[static_cast<std::size_t>(i)];
        d = std::min(d, (feature(i) - last).norm());
        if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
        if (best < 0 || d > dist[static_cast<std::size_t>(best)]) best = i;
      }
      chosen.push_back(best);
    }
  }
  const int K = static_cast<int>(chosen.size());
  std::vector<HandPose> current(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k)
    current[static_cast<std::size_t>(k)] = pass_model.clamp(
        detail::normalised(poses[static_cast<std::size_t>(chosen[static_cast<std::size_t>(k)])]));

  CalibrationResult result;
  result.usable_frames = static_cast<int>(usable.size());
  result.frames.resize(static_cast<std::size_t>(K));
  // The fit before: base shape, initial poses.
  {
    double e = 0.0, c = 0.0;
    for (int k = 0; k < K; ++k) {
      const EnergyTerms terms =
          evaluateOne(base_objective, tileOf(chosen[static_cast<std::size_t>(k)]),
                      current[static_cast<std::size_t>(k)]);
      e += terms.total();
      c += base_objective.confidence(terms);
      result.frames[static_cast<std::size_t>(k)].initial_confidence =
          base_objective.confidence(terms);
    }
    result.initial_energy = e / K;
    result.initial_confidence = c / K;
  }

  Eigen::VectorXd lower, upper;
  shapeBox(lower, upper);
  const int D = dim();
  std::vector<double> shape_vec = ShapeParameters().toVector(options.fit_thickness);
  const CompareThresholds thresholds = options.objective.thresholds;
  std::vector<HypothesisSums> sums;
  std::vector<std::optional<HandModel>> models;
  std::vector<HandPose> placed;
  std::vector<char> degenerate;

  // Joint search of one frame's pose and the shape (pose + shape in one swarm, the shape's
  // part seeded around the current shape): lets articulation and position move with the shape
  // instead of holding the shape where the poses of the last shape put it.
  const int P = options.pose_particles;
  const int PD = HandPose::kNumParameters;
  std::vector<std::vector<double>> frame_shapes(static_cast<std::size_t>(K));
  Eigen::VectorXd stage_lower = lower, stage_upper = upper;
  // `stage`: the rounds' searches (reported as `round` rounds done) or the last ones (kFinal,
  // reported per frame).
  auto jointRound = [&](std::uint64_t round_seed, int generations, bool couple,
                        CalibrationProgress::Stage stage, int round) {
    const bool last = stage == CalibrationProgress::Stage::kFinal;
    const HandModel model(
        ShapeParameters::fromVector(shape_vec.data(), options.fit_thickness).apply(pass_base));
    const TrackerOptions t;
    PSOOptions po = pose_pso.options();
    po.generations = generations;
    PSOOptimizer pso(po);
    for (int k = 0; k < K; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const HandPose& start = current[kk];
      const ObservationTile& tile = tileOf(chosen[kk]);
      Eigen::VectorXd lo(PD + D), hi(PD + D);
      lo.head(PD) = model.bounds().lower;
      hi.head(PD) = model.bounds().upper;
      for (int i = 0; i < 3; ++i) {
        lo[i] = std::max(lo[i], start[i] - t.position_window_mm);
        hi[i] = std::min(hi[i], start[i] + t.position_window_mm);
        if (lo[i] > hi[i]) lo[i] = hi[i] = std::min(std::max(start[i], lo[i]), hi[i]);
      }
      lo.tail(D) = stage_lower;
      hi.tail(D) = stage_upper;
      const std::uint64_t seed = detail::mixSeed(round_seed, kk);
      detail::Normal normal(seed);
      Eigen::MatrixXd pose_population;
      detail::seedPopulation(start, P, t.sigma_position_mm, t.sigma_quaternion, t.sigma_angle,
                             normal, lo.head(PD), hi.head(PD), pose_population);
      Eigen::MatrixXd population(PD + D, P);
      population.topRows(PD) = pose_population;
      std::mt19937_64 proposals(seed ^ 0xF1A6E5ULL);
      auto uniform = [&proposals]() { return static_cast<double>(proposals() >> 11) * 0x1.0p-53; };
      for (int j = 0; j < P; ++j) {
        for (int i = 0; i < D; ++i) {
          double v = shape_vec[static_cast<std::size_t>(i)];
          if (j > 0) v += options.shape_sigma * normal();
          population(PD + i, j) = std::min(std::max(v, lo[PD + i]), hi[PD + i]);
        }
        // Finger proposals for half of the swarm: a finger that the last shape made too long
        // sits flexed to fit, and a shorter finger only fits once it straightens too, a move
        // the swarm's small steps do not make. Particle j ≥ P/2 straightens finger j mod 5 by
        // a uniform fraction and draws its length uniformly within the bounds.
        if (j >= P / 2 && j > 0 && D > 3 + kNumFingers - 1 && hi[PD + 3] > lo[PD + 3]) {
          const int finger = j % kNumFingers;
          const double keep = uniform();
          for (FingerAngle a : {FingerAngle::kBaseFlexion, FingerAngle::kMiddleFlexion,
                                FingerAngle::kDistalFlexion}) {
            const int i = HandPose::index(static_cast<Finger>(finger), a);
            population(i, j) = std::min(std::max(keep * start[i], lo[i]), hi[i]);
          }
          const int li = PD + 3 + finger;
          population(li, j) = lo[li] + uniform() * (hi[li] - lo[li]);
        }
      }
      renderer->setObservation(tile, thresholds);
      const BatchObjective f = [&](const double* x, std::size_t count, std::size_t dimension,
                                   double* costs) {
        placed.resize(count);
        sums.resize(count);
        degenerate.assign(count, 0);
        for (std::size_t p = 0; p < count; ++p) {
          placed[p] = HandPose::fromData(x + p * dimension, static_cast<std::size_t>(PD));
          degenerate[p] = static_cast<char>(!(placed[p].quaternion().norm() > 1e-9));
          if (degenerate[p]) placed[p].setOrientation(Eigen::Quaterniond::Identity());
        }
        // Each hypothesis' model (its own shape) is built and posed on the renderer's worker
        // that renders it.
        renderer->score(ShapedPoser(x, dimension, PD, options.fit_thickness, pass_base, placed),
                        HandModel::kNumPrimitives, count, sums.data());
        for (std::size_t p = 0; p < count; ++p) {
          costs[p] = degenerate[p]
                         ? std::numeric_limits<double>::infinity()
                         : base_objective.energyFromSums(sums[p], placed[p]).total() +
                               prior(x + p * dimension + PD) + (couple ? coupling(placed[p]) : 0.0);
        }
        evaluations += static_cast<std::int64_t>(count);
      };
      const PSOSummary summary = pso.minimize(f, lo, hi, &population, seed);
      current[kk] = detail::normalised(
          HandPose::fromData(summary.best_position.data(), static_cast<std::size_t>(PD)));
      frame_shapes[kk].assign(summary.best_position.data() + PD,
                              summary.best_position.data() + PD + D);
      report(stage, last ? k + 1 : round, last ? K : options.rounds, jointWork(generations));
    }
  };

  for (int round = 0; round < options.rounds; ++round) {
    // Coarse to fine: the first round fits the global scale alone (the largest mismatch, and
    // the one that misleads the poses most), the second adds the palm, the rest fit everything.
    stage_lower = lower;
    stage_upper = upper;
    const int free_dims = round == 0 ? 1 : round == 1 ? 3 : D;
    for (int i = free_dims; i < D; ++i)
      stage_lower[i] = stage_upper[i] = shape_vec[static_cast<std::size_t>(i)];
    jointRound(detail::mixSeed(options.seed, static_cast<std::uint64_t>(2 * round)),
               options.pose_generations, true, CalibrationProgress::Stage::kRounds, round);
    // The shape over all chosen frames at once, every frame's pose held (the sum of Eq. 1 over
    // the frames), the swarm seeded with the current shape and the frames' own estimates.
    const BatchObjective f = [&](const double* x, std::size_t count, std::size_t dimension,
                                 double* costs) {
      models.resize(count);
      for (std::size_t p = 0; p < count; ++p) {
        models[p].emplace(
            ShapeParameters::fromVector(x + p * dimension, options.fit_thickness).apply(pass_base));
        costs[p] = prior(x + p * dimension);
      }
      sums.resize(count);
      for (int k = 0; k < K; ++k) {
        const HandPose& pose = current[static_cast<std::size_t>(k)];
        renderer->setObservation(tileOf(chosen[static_cast<std::size_t>(k)]), thresholds);
        renderer->score(PosedModels(models, pose), HandModel::kNumPrimitives, count, sums.data());
        for (std::size_t p = 0; p < count; ++p)
          costs[p] += base_objective.energyFromSums(sums[p], pose).total() / K;
      }
      evaluations += static_cast<std::int64_t>(count) * K;
    };
    Eigen::MatrixXd population(D, options.shape_particles);
    detail::Normal normal(detail::mixSeed(options.seed, static_cast<std::uint64_t>(2 * round + 1)));
    for (int j = 0; j < options.shape_particles; ++j) {
      for (int i = 0; i < D; ++i) {
        double v = shape_vec[static_cast<std::size_t>(i)];
        if (j >= 1 && j <= K) {
          v = frame_shapes[static_cast<std::size_t>(j - 1)][static_cast<std::size_t>(i)];
        } else if (j > K) {
          v += options.shape_sigma * normal();
        }
        population(i, j) = std::min(std::max(v, stage_lower[i]), stage_upper[i]);
      }
    }
    const PSOSummary s = shape_pso.minimize(
        f, stage_lower, stage_upper, &population,
        detail::mixSeed(options.seed ^ 0x5A17E5EEDULL, static_cast<std::uint64_t>(round)));
    for (int i = 0; i < D; ++i) shape_vec[static_cast<std::size_t>(i)] = s.best_position[i];
    result.round_objective.push_back(s.best_cost);
    report(CalibrationProgress::Stage::kRounds, round + 1, options.rounds, shapeWork(K));
  }

  result.shape = ShapeParameters::fromVector(shape_vec.data(), options.fit_thickness);
  result.description = result.shape.apply(pass_base);
  result.measures = ShapeMeasures::of(result.description);
  const HandModel final_model(result.description);
  // The last pose search with the shape pinned, without the coupling: the shape is settled, and
  // the reported fits are those of the image alone.
  for (int i = 0; i < D; ++i)
    stage_lower[i] = stage_upper[i] = shape_vec[static_cast<std::size_t>(i)];
  jointRound(detail::mixSeed(options.seed, static_cast<std::uint64_t>(2 * options.rounds)),
             options.final_pose_generations, false, CalibrationProgress::Stage::kFinal,
             options.rounds);
  {
    Objective objective(final_model, *renderer, options.objective);
    double e = 0.0, c = 0.0;
    for (int k = 0; k < K; ++k) {
      CalibrationFrame& fr = result.frames[static_cast<std::size_t>(k)];
      fr.index = chosen[static_cast<std::size_t>(k)];
      fr.pose = current[static_cast<std::size_t>(k)];
      const EnergyTerms terms = evaluateOne(objective, tileOf(fr.index), fr.pose);
      fr.energy = terms.total();
      fr.confidence = objective.confidence(terms);
      e += fr.energy;
      c += fr.confidence;
    }
    result.final_energy = e / K;
    result.final_confidence = c / K;
  }
  for (int i = 0; i < D; ++i) {
    const double margin = 0.005 * (upper[i] - lower[i]);
    const double v = shape_vec[static_cast<std::size_t>(i)];
    if (upper[i] > lower[i] && (v <= lower[i] + margin || v >= upper[i] - margin))
      result.at_bound.push_back(parameterName(i));
  }
  return result;
}

CalibrationResult ShapeCalibrator::Impl::run(const std::vector<Observation>& frames,
                                             std::vector<HandPose> poses,
                                             std::vector<double> confidences,
                                             std::int64_t tracking_evaluations,
                                             std::chrono::steady_clock::time_point t0) {
  evaluations = tracking_evaluations;
  const RendererBinding binding = renderer->bindThread();
  pass_base = options.base;
  pass_model = base_model;
  center = ShapeParameters().toVector(options.fit_thickness);
  CalibrationResult result;
  std::vector<double> round_objective;
  double initial_energy = 0.0, initial_confidence = 0.0;
  for (int pass = 1; pass <= options.passes; ++pass) {
    pass_now = pass;
    if (pass > 1) {
      // Better poses, a better shape: the frames tracked again, in order, with the last pass's
      // fit (the first frame's search starts from its last pose), and the calibration repeated
      // from those poses with that fit as the base (docs/calibration.md, "Passes").
      pass_base = result.description;
      pass_model = HandModel(pass_base);
      center = result.shape.toVector(options.fit_thickness);
      if (confidences.size() != frames.size()) confidences.assign(frames.size(), -1.0);
      Tracker tracker(pass_model, trackerOptions(detail::mixSeed(
                                      options.seed, 0x9A55ULL + static_cast<std::uint64_t>(pass))));
      tracker.reset(pass_model.clamp(detail::normalised(poses.front())));
      // The last pass's pose of each frame: its final fit where the frame was chosen.
      std::vector<HandPose> last = poses;
      for (const CalibrationFrame& f : result.frames)
        last[static_cast<std::size_t>(f.index)] = f.pose;
      Objective objective(pass_model, *renderer, options.objective);
      ObservationTile tile;  // a poorly re-tracked frame's, as the tracker made it (makeTile)
      std::vector<float> readings;  // makeTile()'s work buffer
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const Observation& frame = view(frames, i);
        bool poor = false;
        const TrackResult r = trackFrame(tracker, frame, &poor);
        poses[i] = r.pose;
        confidences[i] = r.state == TrackerState::kNoHand ? -1.0 : r.confidence;
        // The re-tracking re-initialises a frame it cannot follow, as the first tracking does
        // (trackFrame; docs/calibration.md, "Session 20"). A frame whose followed fit was poor,
        // or that still fits poorly (below the tracker's lost_confidence, a poor fit by the
        // tracker's own measure), keeps the last pass's pose where that fits better with the
        // new shape: frames that are not consecutive (every 20th of a recording, or frames that
        // each initialise by themselves) are more than a tracker can follow, and a pose from the
        // frame's own initialisation can still fit worse than the last pass's (without `poor`
        // here one at 0.5 replaced one at 0.9). Without this a later pass could drop below
        // min_frames usable frames although the first one had them, or fit the shape to the
        // poor poses and end far from the last pass's fit ("Session 18"). The kept pose is
        // scored on the tracker's kind of tile (makeTile, not the calibrator's closed
        // area-weighted one), so that its confidence compares with the re-tracked one.
        if ((poor || confidences[i] <
                         std::max(options.min_confidence, tracker.options().lost_confidence)) &&
            frame.roi.width > 0 && frame.roi.height > 0) {
          makeTile(frame, options.tile_size, options.tile_size, tile, readings);
          const HandPose kept = pass_model.clamp(detail::normalised(last[i]));
          const double c = objective.confidence(evaluateOne(objective, tile, kept));
          if (c > confidences[i]) {
            poses[i] = kept;
            confidences[i] = c;
          }
        }
        report(CalibrationProgress::Stage::kTracking, static_cast<int>(i) + 1,
               static_cast<int>(frames.size()), trackWork());
      }
    }
    CalibrationResult r = runPass(frames, poses, confidences);
    // The pass's factors are relative to its base: composed with the centre, relative to
    // options.base (every factor multiplies, ShapeParameters::apply).
    std::vector<double> v = r.shape.toVector(options.fit_thickness);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] *= center[i];
    r.shape = ShapeParameters::fromVector(v.data(), options.fit_thickness);
    r.description = r.shape.apply(options.base);
    r.measures = ShapeMeasures::of(r.description);
    if (pass == 1) {
      initial_energy = r.initial_energy;
      initial_confidence = r.initial_confidence;
    }
    round_objective.insert(round_objective.end(), r.round_objective.begin(),
                           r.round_objective.end());
    result = std::move(r);
  }
  result.initial_energy = initial_energy;
  result.initial_confidence = initial_confidence;
  result.round_objective = std::move(round_objective);
  result.evaluations = evaluations;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace handtrack
