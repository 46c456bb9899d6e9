// handtrack_bench --mode soak: a long synthetic run of the loop a user's program runs (colour +
// depth frames through ObservationBuilder, told Tracker::handPrior(), then Tracker::track(), as
// examples/handtrack_demo.cpp does), through a scenario that exercises what a real session
// brings: the motion of the synthetic sequence (synth/sequence.hpp) played back and forth, the
// hand leaving the view and coming back, bursts of occlusion, and corrupt frames (an empty depth
// image, NaN float depth, a depth image of the wrong size) that the builder must reject with
// handtrack's error while the loop goes on.
//
// It counts the heap allocations inside each frame's builder + tracker work
// (allocation_counter.hpp), reads the resident memory every report_every frames, prints a table
// and a final JSON line, and fails (returns 1) when a frame is unaccounted for, a corrupt frame
// is not rejected as expected, a steady-state frame allocates, or the resident memory grows by
// max_rss_growth_kb or more after the warm-up. docs/reliability_soak.md describes the scenario
// and the figures.
#pragma once

#include <string>

namespace handtrack::bench {

struct SoakOptions {
  int frames = 10000;      ///< frames fed to the loop
  unsigned seed = 1;       ///< seed of the scenario (occlusion bursts, exit directions)
  int report_every = 500;  ///< a table row (and an --output record) every this many frames
  std::string output;      ///< per-interval figures: JSON Lines, or CSV when it ends in .csv
  int warmup = 200;        ///< frames before the steady state can begin; RSS baseline after them
  /// A tracked frame is steady once this many frames in a row before it were tracked ones (the
  /// first frames after a recovery, a rejected frame or an occlusion's end are not).
  int settle = 5;
  int width = 640;  ///< camera size: 640 x 480 (Kinect v1) or 320 x 240 (the same camera halved)
  int height = 480;
  int threads = 0;            ///< renderer threads (0 = all cores)
  int trace_allocations = 0;  ///< print the call stacks of the first N steady-state allocations
  double max_rss_growth_kb = 1024.0;  ///< fail at this much growth after the warm-up, or more
};

/// Runs the soak; returns the process exit code (0: every check passed).
int runSoak(const SoakOptions& options);

}  // namespace handtrack::bench
