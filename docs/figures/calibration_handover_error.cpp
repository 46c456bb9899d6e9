// The error of handtrack_track --calibrate N's poses on a handtrack_demo recording, against the
// sequence's truth (docs/calibration.md, "The hand-over after --calibrate", the recordings'
// table): the records of frames N and after, posed with OUT/hand_calibrated.json, against the
// truth of the demo's sequence of FRAMES frames posed with a hand SCALE x the default.
// Not built by CMake; from the repository root after building build/ (one command line):
//   g++ -O2 -std=c++17 -Iinclude -Ibuild/include -I/usr/include/eigen3 -I/usr/include/opencv4
//   docs/figures/calibration_handover_error.cpp build/src/libhandtrack.a -lopencv_imgproc
//   -lopencv_imgcodecs -lopencv_core -lEGL -lpthread -o /tmp/handover_error
// e.g. for the first row:
//   build/examples/handtrack_demo --hand-scale 0.8 --frames 90 --output out/small --save-frames
//   out/small/frames build/examples/handtrack_track --input out/small/frames --calibrate 60
//   --output out/small_track /tmp/handover_error out/small_track 90 60 0.8
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <handtrack/eval/metrics.hpp>
#include <handtrack/handtrack.hpp>
#include <handtrack/synth/sequence.hpp>
#include <nlohmann/json.hpp>
namespace ht = handtrack;
int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s OUT FRAMES N SCALE\n", argv[0]);
    return 2;
  }
  std::string out = argv[1];
  int F = std::atoi(argv[2]), N = std::atoi(argv[3]);
  double sc = std::atof(argv[4]);
  ht::HandDescription d = ht::HandDescription::defaultRight();
  d.scale *= sc;
  ht::HandModel truem(d), defm, fit(ht::HandDescription::load(out + "/hand_calibrated.json"));
  auto r = ht::createRenderer();
  ht::synth::SequenceOptions so;
  so.frames = F;
  ht::synth::SyntheticSequence seq(truem, *r, so);
  std::ifstream in(out + "/track.jsonl");
  std::string line;
  std::vector<double> e;
  int i = 0;
  while (std::getline(in, line)) {
    auto j = nlohmann::json::parse(line);
    int f = j["frame"];
    if (f >= N) {
      ht::HandPose p;
      for (int k = 0; k < ht::HandPose::kNumParameters; ++k)
        p[k] = j["pose"][ht::HandPose::parameterName(k)].get<double>();
      e.push_back(ht::eval::keypointError(fit, p, truem, seq.groundTruth(f)));
    }
    ++i;
  }
  std::vector<double> s = e;
  std::sort(s.begin(), s.end());
  double m = 0;
  for (double x : e) m += x;
  m /= e.size();
  double f10 = 0;
  for (int k = 0; k < 10 && k < (int)e.size(); ++k) f10 += e[k] / 10;
  std::printf("%s: frames %d.. mean %.2f median %.2f first10 %.2f max %.2f\n", out.c_str(), N, m,
              s[s.size() / 2], f10, s.back());
}
