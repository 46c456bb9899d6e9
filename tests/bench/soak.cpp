// handtrack_bench --mode soak (soak.hpp; docs/reliability_soak.md).
#include "soak.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <handtrack/handtrack.hpp>

#include "allocation_counter.hpp"

namespace handtrack::bench {
namespace {

using Clock = std::chrono::steady_clock;

// --- The scenario ------------------------------------------------------------------------------

enum class Corruption { kNone, kEmptyDepth, kNanDepth, kWrongSize };
enum class Occlusion { kNone, kSlab, kDropout };

constexpr std::array<const char*, 3> kCorruptionNames = {"empty_depth", "nan_depth", "wrong_size"};
int corruptionIndex(Corruption c) { return static_cast<int>(c) - 1; }

// What frame f of the soak shows.
struct FramePlan {
  int motion_frame = 0;      // frame of the 360-frame synthetic sequence whose pose is shown
  double offset_x_mm = 0.0;  // the hand translated along the camera's x axis (leaving the view)
  bool out_of_view = false;  // the offset puts the whole hand outside the image
  Occlusion occlusion = Occlusion::kNone;
  Corruption corruption = Corruption::kNone;
};

std::uint64_t splitmix(std::uint64_t seed, std::uint64_t counter) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (counter + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// A cycle of kCycle frames, repeated (burst placement and exit direction drawn per cycle from
// the seed):
//   - the motion: the synthetic sequence's 360 frames forward, then backward (0..359..1, 0..),
//     so the motion never jumps;
//   - the hand leaves the view: from phase 500 it slides along x (cosine ease, 30 frames) to
//     kExitMm off the axis, to the left or the right, stays out of the view for 60 frames and
//     slides back in 30 frames;
//   - two occlusion bursts of 6-15 frames: a slab 150 mm in front of the hand over 60 % of it
//     (phase 250-449), and the depth of the hand's central 80 % x 80 % dropped (phase 700-929);
//   - corrupt frames every kCorruptEvery frames (frame % 97 == 47), in turn an empty depth
//     image, NaN in the float depth, a depth image 16 x 12 pixels short of the camera's size.
class Scenario {
 public:
  static constexpr int kCycle = 1000;
  static constexpr int kExitStart = 500, kExitRamp = 30, kExitHold = 60;
  static constexpr double kExitMm = 480.0;  // at the hand's 500 mm: well outside the 58° view
  static constexpr int kCorruptEvery = 97, kCorruptPhase = 47;

  explicit Scenario(unsigned seed) : seed_(seed) {}

  FramePlan plan(int f) const {
    FramePlan p;
    const int m = f % 718;
    p.motion_frame = m < 360 ? m : 718 - m;
    const int cycle = f / kCycle;
    const int phase = f % kCycle;
    const std::uint64_t r = splitmix(seed_, static_cast<std::uint64_t>(cycle));
    const double direction = (r & 1U) != 0 ? 1.0 : -1.0;
    const int t = phase - kExitStart;
    if (t >= 0 && t < 2 * kExitRamp + kExitHold) {
      double ramp = 1.0;
      if (t < kExitRamp) {
        ramp = ease(static_cast<double>(t + 1) / kExitRamp);
      } else if (t >= kExitRamp + kExitHold) {
        ramp = ease(static_cast<double>(2 * kExitRamp + kExitHold - 1 - t) / kExitRamp);
      }
      p.offset_x_mm = direction * kExitMm * ramp;
      p.out_of_view = t >= kExitRamp && t < kExitRamp + kExitHold;
    }
    const int slab_start = 250 + static_cast<int>((r >> 8) % 200);
    const int slab_length = 6 + static_cast<int>((r >> 16) % 10);
    const int drop_start = 700 + static_cast<int>((r >> 24) % 230);
    const int drop_length = 6 + static_cast<int>((r >> 32) % 10);
    if (phase >= slab_start && phase < slab_start + slab_length) p.occlusion = Occlusion::kSlab;
    if (phase >= drop_start && phase < drop_start + drop_length) p.occlusion = Occlusion::kDropout;
    if (f % kCorruptEvery == kCorruptPhase) {
      p.corruption = static_cast<Corruption>(1 + (f / kCorruptEvery) % 3);
    }
    return p;
  }

 private:
  static double ease(double u) { return 0.5 - 0.5 * std::cos(3.14159265358979323846 * u); }
  unsigned seed_;
};

// --- The frames ----------------------------------------------------------------------------

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

// Renders the soak's frames into buffers it owns (no allocation per frame): the hand of the
// synthetic sequence at the plan's pose, coloured as SyntheticSequence colours it (checked at
// construction: without offset or occlusion a frame equals SyntheticSequence::frame() byte for
// byte), then the plan's occlusion.
class SoakFrames {
 public:
  SoakFrames(const HandModel& model, Renderer& renderer, const CameraIntrinsics& camera)
      : model_(model),
        renderer_(renderer),
        camera_(camera),
        sequence_(model, renderer, sequenceOptions(camera)),
        color_(camera.height, camera.width, CV_8UC3),
        depth_(camera.height, camera.width, CV_32FC1),
        primitives_(HandModel::kNumPrimitives) {
    // SyntheticSequence's background: a blue-grey gradient with a 32-pixel checker.
    const auto width = static_cast<std::size_t>(camera.width);
    const auto height = static_cast<std::size_t>(camera.height);
    background_.resize(3 * width * height);
    const double row_scale = height > 1 ? 110.0 / static_cast<double>(height - 1) : 0.0;
    for (std::size_t y = 0; y < height; ++y) {
      for (std::size_t x = 0; x < width; ++x) {
        const bool check = ((x / 32) + (y / 32)) % 2 == 0;
        const double g = 70.0 + row_scale * static_cast<double>(y) + (check ? 12.0 : -12.0);
        std::uint8_t* bgr = &background_[3 * (y * width + x)];
        bgr[0] = toByte(g + 45.0);
        bgr[1] = toByte(g + 5.0);
        bgr[2] = toByte(g - 15.0);
      }
    }
    checkAgainstSequence();
  }

  const cv::Mat& color() const { return color_; }
  const cv::Mat& depth() const { return depth_; }
  const HandPose& truth() const { return truth_; }
  int handPixels() const { return hand_pixels_; }

  void render(const FramePlan& plan) {
    truth_ = sequence_.groundTruth(plan.motion_frame);
    HandPose shown = truth_;
    shown[HandPose::kPositionX] += plan.offset_x_mm;
    truth_ = shown;
    model_.computePrimitives(&shown, 1, primitives_.data());
    auto* depth = depth_.ptr<float>(0);
    const std::size_t n = static_cast<std::size_t>(camera_.width) * camera_.height;
    std::fill(depth, depth + n, 0.0F);
    renderer_.renderDepth(camera_, primitives_.data(), primitives_.size(), depth);

    // Colour as SyntheticSequence does: skin tone darkening by up to 35 % over the first 80 mm
    // behind the nearest reading, over the background.
    int x0 = camera_.width, y0 = camera_.height, x1 = -1, y1 = -1;
    float nearest = std::numeric_limits<float>::infinity();
    hand_pixels_ = 0;
    for (int y = 0; y < camera_.height; ++y) {
      for (int x = 0; x < camera_.width; ++x) {
        const float z = depth[static_cast<std::size_t>(y) * camera_.width + x];
        if (z <= 0.0F) continue;
        ++hand_pixels_;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
        nearest = std::min(nearest, z);
      }
    }
    std::uint8_t* color = color_.ptr<std::uint8_t>(0);
    std::copy(background_.begin(), background_.end(), color);
    for (std::size_t p = 0; p < n; ++p) {
      const float z = depth[p];
      if (z <= 0.0F) continue;
      const double k = 1.0 - 0.35 * std::min(static_cast<double>(z - nearest) / 80.0, 1.0);
      std::uint8_t* bgr = color + 3 * p;
      bgr[0] = toByte(138.0 * k);
      bgr[1] = toByte(172.0 * k);
      bgr[2] = toByte(224.0 * k);
    }
    if (hand_pixels_ == 0 || plan.occlusion == Occlusion::kNone) return;

    const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
    if (plan.occlusion == Occlusion::kSlab) {
      // A grey board 150 mm in front of the hand's nearest point over the left 60 % of it.
      const int margin = 8;
      const int left = std::max(0, x0 - margin);
      const int right = std::min(camera_.width - 1, x0 + (6 * bw) / 10);
      const int top = std::max(0, y0 - margin);
      const int bottom = std::min(camera_.height - 1, y1 + margin);
      const float slab = std::max(100.0F, nearest - 150.0F);
      for (int y = top; y <= bottom; ++y) {
        for (int x = left; x <= right; ++x) {
          const std::size_t p = static_cast<std::size_t>(y) * camera_.width + x;
          depth[p] = slab;
          color[3 * p] = color[3 * p + 1] = color[3 * p + 2] = 96;
        }
      }
    } else {
      // No reading over the central 80 % x 80 % of the hand's box (an IR-absorbing glove, a
      // sensor dropout); the colour still shows the hand.
      const int left = x0 + bw / 10, right = x1 - bw / 10;
      const int top = y0 + bh / 10, bottom = y1 - bh / 10;
      for (int y = top; y <= bottom; ++y) {
        for (int x = left; x <= right; ++x)
          depth[static_cast<std::size_t>(y) * camera_.width + x] = 0;
      }
    }
  }

  // The corrupt frame's depth: NaN over a run of 8 pixels through the middle of the image
  // (rendered anew next frame).
  void poisonDepth() {
    float* row = depth_.ptr<float>(camera_.height / 2);
    for (int x = camera_.width / 2 - 4; x < camera_.width / 2 + 4; ++x) {
      row[x] = std::numeric_limits<float>::quiet_NaN();
    }
  }

 private:
  static synth::SequenceOptions sequenceOptions(const CameraIntrinsics& camera) {
    synth::SequenceOptions o;
    o.camera = camera;
    return o;
  }

  void checkAgainstSequence() {
    synth::SyntheticFrame frame;
    for (int i : {0, 120, 300}) {
      sequence_.frame(i, frame);
      FramePlan plan;
      plan.motion_frame = i;
      render(plan);
      const std::size_t n = frame.observation.depth.size();
      const bool same =
          std::equal(frame.color_bgr.begin(), frame.color_bgr.end(), color_.ptr<std::uint8_t>(0)) &&
          std::memcmp(frame.observation.depth.data(), depth_.ptr<float>(0), n * sizeof(float)) == 0;
      if (!same) {
        throw RuntimeError("soak: the soak's frame " + std::to_string(i) +
                           " differs from SyntheticSequence::frame(" + std::to_string(i) +
                           "): the generator no longer renders the synthetic sequence");
      }
    }
  }

  const HandModel& model_;
  Renderer& renderer_;
  CameraIntrinsics camera_;
  synth::SyntheticSequence sequence_;
  cv::Mat color_, depth_;
  std::vector<PrimitiveInstance> primitives_;
  std::vector<std::uint8_t> background_;
  HandPose truth_;
  int hand_pixels_ = 0;
};

// --- Resident memory --------------------------------------------------------------------------

// Resident set size, kB, from /proc/self/statm (no allocation: read() into a stack buffer).
long residentKb() {
  const int fd = ::open("/proc/self/statm", O_RDONLY);
  if (fd < 0) throw RuntimeError("soak: cannot open /proc/self/statm");
  char buf[256];
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) throw RuntimeError("soak: cannot read /proc/self/statm");
  buf[n] = '\0';
  char* end = nullptr;
  std::strtol(buf, &end, 10);                     // size
  const long pages = std::strtol(end, &end, 10);  // resident
  return pages * (sysconf(_SC_PAGESIZE) / 1024);
}

// --- Counting ------------------------------------------------------------------------------

// Frames and the allocations inside their builder + tracker work, per category.
struct Category {
  std::int64_t frames = 0;
  std::int64_t allocations = 0;
  std::int64_t frames_allocating = 0;
  void add(std::int64_t allocs) {
    ++frames;
    allocations += allocs;
    frames_allocating += allocs > 0;
  }
  double perFrame() const {
    return frames > 0 ? static_cast<double>(allocations) / static_cast<double>(frames) : 0.0;
  }
  nlohmann::json json() const {
    return {{"frames", frames},
            {"allocations", allocations},
            {"allocations_per_frame", perFrame()},
            {"frames_allocating", frames_allocating}};
  }
};

}  // namespace

int runSoak(const SoakOptions& o) {
  const auto start = Clock::now();
  if (o.frames < 1)
    throw InvalidArgument("soak: --frames must be >= 1, got " + std::to_string(o.frames));
  if (o.report_every < 1) {
    throw InvalidArgument("soak: --report-every must be >= 1, got " +
                          std::to_string(o.report_every));
  }
  if (o.warmup < 0 || o.warmup >= o.frames) {
    throw InvalidArgument("soak: --warmup must be in [0, frames), got " + std::to_string(o.warmup) +
                          " for " + std::to_string(o.frames) + " frames");
  }
  CameraIntrinsics camera = CameraIntrinsics::kinectV1();
  if (o.width == 320 && o.height == 240) {
    camera = camera.scaled(0.5);
  } else if (!(o.width == 640 && o.height == 480)) {
    throw InvalidArgument("soak: the camera must be 640x480 or 320x240, got " +
                          std::to_string(o.width) + "x" + std::to_string(o.height));
  }

  const HandModel model;
  auto frame_renderer = createRenderer();
  SoakFrames frames(model, *frame_renderer, camera);
  const Scenario scenario(o.seed);
  TrackerOptions tracker_options;  // defaults: 64 particles x 25 generations, CPU renderer
  tracker_options.renderer.threads = o.threads;
  Tracker tracker(model, tracker_options);
  ObservationBuilder builder;
  Observation observation;
  TrackResult result;
  BuildReport report;
  std::cerr << "soak: " << o.frames << " frames, camera " << camera.width << "x" << camera.height
            << ", renderer " << tracker.renderer().info() << ", allocation counting: operator new"
            << (countsMalloc() ? " and malloc" : " only") << "\n";

  std::ofstream out;
  const bool csv = o.output.size() >= 4 && o.output.compare(o.output.size() - 4, 4, ".csv") == 0;
  if (!o.output.empty()) {
    out.open(o.output);
    if (!out) throw RuntimeError("soak: cannot open " + o.output + " for writing");
    if (csv) {
      out << "frame,rss_kb,allocations,steady_allocations,tracking,lost,initialising,no_hand,"
             "rejected\n";
    }
  }

  // Frame accounting.
  std::array<std::int64_t, 4>
      by_state{};  // TrackerState order: no_hand, initialising, tracking, lost
  std::array<std::int64_t, 3> rejected{};  // kCorruptionNames order
  std::int64_t unexpected_errors = 0, corrupt_accepted = 0, visible_while_out = 0;
  Category steady, tracked_settling, initialising, lost, no_hand, rejected_frames;
  // Losses and recoveries: an interruption starts when tracking gives way to lost or no_hand,
  // and ends (a recovery) at the next tracked frame.
  std::int64_t losses = 0, exits = 0, recoveries = 0;
  std::int64_t interruption_start = -1, longest_recovery = 0, recovery_frames = 0;
  std::int64_t first_steady_allocation = -1;
  int tracked_run = 0;  // tracked frames in a row just before this one
  std::optional<TrackerState> last_state;
  std::vector<double> deltas;
  deltas.reserve(static_cast<std::size_t>(o.frames));
  long rss_warm = -1, rss_max_after = 0;
  std::int64_t interval_allocations = 0, interval_steady_allocations = 0;
  double work_seconds = 0.0;

  std::printf("%8s %9s %12s %10s %9s %6s %6s %8s %9s\n", "frame", "rss(MB)", "allocations",
              "steady", "tracking", "lost", "init", "no_hand", "rejected");
  if (o.trace_allocations > 0) setAllocationTraceLimit(o.trace_allocations);

  for (int f = 0; f < o.frames; ++f) {
    if (f == o.warmup) rss_warm = residentKb();
    const FramePlan plan = scenario.plan(f);
    frames.render(plan);
    if (plan.out_of_view && frames.handPixels() > 0) ++visible_while_out;
    if (plan.corruption == Corruption::kNanDepth) frames.poisonDepth();
    const cv::Mat& color = frames.color();
    cv::Mat depth;  // a header on the frame's buffer (no allocation), or empty
    if (plan.corruption == Corruption::kWrongSize) {
      depth = frames.depth()(cv::Rect(0, 0, camera.width - 16, camera.height - 12));
    } else if (plan.corruption != Corruption::kEmptyDepth) {
      depth = frames.depth();
    }
    const bool candidate =
        f >= o.warmup && plan.corruption == Corruption::kNone && tracked_run >= o.settle;

    // The counted work: what a user's loop runs per frame.
    if (candidate && o.trace_allocations > 0) traceAllocations(true);
    const AllocationCount a0 = allocationCount();
    const auto t0 = Clock::now();
    bool rejected_frame = false;
    const char* message = nullptr;
    bool invalid_argument = false;
    try {
      builder.build(color, depth, camera, observation, tracker.handPrior(), &report);
      tracker.track(observation, result);
    } catch (const InvalidArgument& e) {
      rejected_frame = true;
      invalid_argument = true;
      message = e.what();
      // Kept past the handler: what() of an exception dies with it, so classify here.
      if (plan.corruption != Corruption::kNone) {
        static constexpr std::array<const char*, 3> kExpected = {
            "the depth image is empty", "float depth must be finite", "but the camera is"};
        if (std::strstr(message,
                        kExpected[static_cast<std::size_t>(corruptionIndex(plan.corruption))]) ==
            nullptr) {
          invalid_argument = false;
          std::fprintf(stderr, "soak: frame %d (%s): unexpected message: %s\n", f,
                       kCorruptionNames[static_cast<std::size_t>(corruptionIndex(plan.corruption))],
                       message);
        }
      } else {
        std::fprintf(stderr, "soak: frame %d: a valid frame was rejected: %s\n", f, message);
        invalid_argument = false;
      }
    } catch (const std::exception& e) {
      rejected_frame = true;
      std::fprintf(stderr, "soak: frame %d: unexpected error (not InvalidArgument): %s\n", f,
                   e.what());
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::int64_t allocs = allocationCount().total() - a0.total();
    if (o.trace_allocations > 0) traceAllocations(false);
    work_seconds += seconds;
    interval_allocations += allocs;

    if (rejected_frame) {
      if (plan.corruption != Corruption::kNone && invalid_argument) {
        ++rejected[static_cast<std::size_t>(corruptionIndex(plan.corruption))];
        rejected_frames.add(allocs);
      } else {
        ++unexpected_errors;  // not accounted: fails the run
      }
      tracked_run = 0;
    } else {
      if (plan.corruption != Corruption::kNone) {
        ++corrupt_accepted;
        std::fprintf(stderr, "soak: frame %d: the corrupt frame (%s) was not rejected\n", f,
                     kCorruptionNames[static_cast<std::size_t>(corruptionIndex(plan.corruption))]);
      }
      const TrackerState state = result.state;
      ++by_state[static_cast<std::size_t>(state)];
      const bool tracking = state == TrackerState::kTracking;
      if (tracking && candidate) {
        steady.add(allocs);
        interval_steady_allocations += allocs;
        if (allocs > 0 && first_steady_allocation < 0) first_steady_allocation = f;
      } else if (tracking) {
        tracked_settling.add(allocs);
      } else if (state == TrackerState::kInitialising) {
        initialising.add(allocs);
      } else if (state == TrackerState::kLost) {
        lost.add(allocs);
      } else {
        no_hand.add(allocs);
      }
      if (state == TrackerState::kLost) ++losses;
      if (state == TrackerState::kNoHand && last_state && *last_state != TrackerState::kNoHand) {
        ++exits;
      }
      if ((state == TrackerState::kLost || state == TrackerState::kNoHand) &&
          last_state == TrackerState::kTracking) {
        interruption_start = f;
      }
      if (tracking && interruption_start >= 0) {
        ++recoveries;
        const std::int64_t frames_to_recover = f - interruption_start;
        recovery_frames += frames_to_recover;
        longest_recovery = std::max(longest_recovery, frames_to_recover);
        interruption_start = -1;
      }
      if (tracking && !plan.out_of_view && plan.occlusion == Occlusion::kNone) {
        deltas.push_back(eval::phalanxEndpointError(model, result.pose, frames.truth()));
      }
      tracked_run = tracking ? tracked_run + 1 : 0;
      last_state = state;
    }

    if ((f + 1) % o.report_every == 0 || f + 1 == o.frames) {
      const long rss = residentKb();
      if (f >= o.warmup) rss_max_after = std::max(rss_max_after, rss);
      const std::int64_t rejected_total = rejected[0] + rejected[1] + rejected[2];
      std::printf("%8d %9.2f %12lld %10lld %9lld %6lld %6lld %8lld %9lld\n", f + 1,
                  static_cast<double>(rss) / 1024.0, static_cast<long long>(interval_allocations),
                  static_cast<long long>(interval_steady_allocations),
                  static_cast<long long>(by_state[2]), static_cast<long long>(by_state[3]),
                  static_cast<long long>(by_state[1]), static_cast<long long>(by_state[0]),
                  static_cast<long long>(rejected_total));
      std::fflush(stdout);
      if (out.is_open()) {
        if (csv) {
          out << f + 1 << ',' << rss << ',' << interval_allocations << ','
              << interval_steady_allocations << ',' << by_state[2] << ',' << by_state[3] << ','
              << by_state[1] << ',' << by_state[0] << ',' << rejected_total << '\n';
        } else {
          nlohmann::json j = {{"frame", f + 1},
                              {"rss_kb", rss},
                              {"allocations", interval_allocations},
                              {"steady_allocations", interval_steady_allocations},
                              {"tracking", by_state[2]},
                              {"lost", by_state[3]},
                              {"initialising", by_state[1]},
                              {"no_hand", by_state[0]},
                              {"rejected", rejected_total}};
          out << j.dump() << '\n';
        }
        out.flush();
      }
      interval_allocations = 0;
      interval_steady_allocations = 0;
    }
  }
  if (out.is_open()) {
    out.close();
    if (!out) throw RuntimeError("soak: cannot write " + o.output);
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();

  const std::int64_t rejected_total = rejected[0] + rejected[1] + rejected[2];
  const std::int64_t accounted =
      by_state[0] + by_state[1] + by_state[2] + by_state[3] + rejected_total;
  const long growth_kb = rss_max_after - rss_warm;
  const double steady_per_frame = steady.perFrame();

  std::printf(
      "\nframes in %d = tracked %lld + lost %lld + initialising %lld + rejected %lld (empty depth "
      "%lld, NaN depth %lld, wrong size %lld) + no hand %lld = %lld accounted\n",
      o.frames, static_cast<long long>(by_state[2]), static_cast<long long>(by_state[3]),
      static_cast<long long>(by_state[1]), static_cast<long long>(rejected_total),
      static_cast<long long>(rejected[0]), static_cast<long long>(rejected[1]),
      static_cast<long long>(rejected[2]), static_cast<long long>(by_state[0]),
      static_cast<long long>(accounted));
  std::printf(
      "losses %lld, exits from view %lld, recoveries %lld (longest %lld frames); resident memory "
      "%.2f MB after %d warm-up frames, grew by %ld kB after; steady state: %lld frames, %lld "
      "allocations (%.3f per frame); %.1f frames/s (builder + tracker), %.0f s in all\n",
      static_cast<long long>(losses), static_cast<long long>(exits),
      static_cast<long long>(recoveries), static_cast<long long>(longest_recovery),
      static_cast<double>(rss_warm) / 1024.0, o.warmup, growth_kb,
      static_cast<long long>(steady.frames), static_cast<long long>(steady.allocations),
      steady_per_frame, o.frames / work_seconds, wall_s);

  std::vector<std::string> failures;
  if (accounted != o.frames) {
    failures.push_back(std::to_string(o.frames - accounted) + " frame(s) unaccounted for");
  }
  if (unexpected_errors > 0) {
    failures.push_back(std::to_string(unexpected_errors) + " unexpected error(s)");
  }
  if (corrupt_accepted > 0) {
    failures.push_back(std::to_string(corrupt_accepted) + " corrupt frame(s) not rejected");
  }
  if (visible_while_out > 0) {
    failures.push_back("the scenario showed the hand in " + std::to_string(visible_while_out) +
                       " frame(s) meant to be out of view");
  }
  if (steady.frames == 0) failures.push_back("no steady-state frame: nothing was checked");
  if (steady.allocations > 0) {
    failures.push_back(std::to_string(steady.allocations) + " allocation(s) in " +
                       std::to_string(steady.frames_allocating) +
                       " steady-state frame(s), the first at frame " +
                       std::to_string(first_steady_allocation) +
                       " (--trace-allocations N prints their call stacks)");
  }
  if (static_cast<double>(growth_kb) >= o.max_rss_growth_kb) {
    failures.push_back("resident memory grew by " + std::to_string(growth_kb) +
                       " kB after the warm-up (limit " +
                       std::to_string(static_cast<long>(o.max_rss_growth_kb)) + " kB)");
  }

  nlohmann::json j;
  j["mode"] = "soak";
  j["backend"] = tracker.renderer().name();
  j["renderer"] = tracker.renderer().info();
  j["camera"] = std::to_string(camera.width) + "x" + std::to_string(camera.height);
  j["particles"] = tracker_options.particles;
  j["generations"] = tracker_options.generations;
  j["seed"] = o.seed;
  j["frames"] = o.frames;
  j["accounted"] = accounted;
  j["tracking"] = by_state[2];
  j["lost"] = by_state[3];
  j["initialising"] = by_state[1];
  j["no_hand"] = by_state[0];
  j["rejected"] = {{kCorruptionNames[0], rejected[0]},
                   {kCorruptionNames[1], rejected[1]},
                   {kCorruptionNames[2], rejected[2]}};
  j["rejected_total"] = rejected_total;
  j["unexpected_errors"] = unexpected_errors;
  j["corrupt_accepted"] = corrupt_accepted;
  j["losses"] = losses;
  j["exits"] = exits;
  j["recoveries"] = recoveries;
  j["longest_recovery_frames"] = longest_recovery;
  j["mean_recovery_frames"] =
      recoveries > 0 ? static_cast<double>(recovery_frames) / static_cast<double>(recoveries) : 0.0;
  const eval::SequenceError e = deltas.empty() ? eval::SequenceError{} : eval::summarize(deltas);
  j["delta_median_mm"] = e.median;
  j["delta_mean_mm"] = e.mean;
  j["warmup_frames"] = o.warmup;
  j["rss_warm_mb"] = static_cast<double>(rss_warm) / 1024.0;
  j["rss_max_mb"] = static_cast<double>(rss_max_after) / 1024.0;
  j["rss_growth_kb"] = growth_kb;
  j["counts_malloc"] = countsMalloc();
  j["steady_frames"] = steady.frames;
  j["steady_allocations"] = steady.allocations;
  j["steady_allocations_per_frame"] = steady_per_frame;
  j["allocations_by_kind"] = {{"steady", steady.json()},
                              {"tracking_settling", tracked_settling.json()},
                              {"initialising", initialising.json()},
                              {"lost", lost.json()},
                              {"no_hand", no_hand.json()},
                              {"rejected", rejected_frames.json()}};
  j["fps"] = o.frames / work_seconds;
  j["wall_s"] = wall_s;
  j["ok"] = failures.empty();
  j["failures"] = failures;
  std::cout << j.dump() << std::endl;
  for (const std::string& failure : failures) std::cerr << "soak: FAILED: " << failure << "\n";
  return failures.empty() ? 0 : 1;
}

}  // namespace handtrack::bench
