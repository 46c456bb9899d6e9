// What the realistic scene's sensor takes from the hand's outline, and how Eq. 1 answers it
// (docs/calibration.md, "Session 17"). For a hand SCALE x the default, clean (SCENE 0) or in the
// realistic scene (SCENE 1, SceneOptions::all(), frames through ObservationBuilder with the true
// pose's prior), every 4th frame of the 120-frame sequence of seed SEED: the calibrator's 3 x 3
// closing of the hand's readings, then optionally a fill of the unread pixels that touch the hand
// (PHI: the share filled, a fixed dither; MODE 0 all of them, 1 those with a background reading
// within 2 pixels, 2 those without). Prints the share of the true silhouette covered, the
// pixels outside it that the observation calls hand, and where Eq. 1 at the true pose is lowest
// against the radii alone (scale x s with every length divided by s; a parabola through the
// lowest three of s = 0.96 ... 1.04). With DUMP=PREFIX set, writes PREFIX_40.png and
// PREFIX_76.png (white: hand kept, red: hand lost, blue: called hand outside it, grey: a
// background reading, black: no reading). Not built by CMake; from the repository root after
// building build/ (one command line):
//   g++ -O2 -std=c++17 -Iinclude -Ibuild/include -I/usr/include/eigen3 -I/usr/include/opencv4
//   docs/figures/calibration_outline.cpp build/src/libhandtrack.a -lopencv_imgcodecs
//   -lopencv_imgproc -lopencv_core -lEGL -lGL -lpthread -o /tmp/outline
// and the documented rows: for s in 1 2 3; do for h in 0.8 1.0 1.2; do /tmp/outline $h 0 0 0 $s;
// for c in "0 0" "0.5 1" "1 1"; do /tmp/outline $h 1 $c $s; done; done; done
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <handtrack/handtrack.hpp>
#include <handtrack/synth/scene.hpp>
#include <handtrack/synth/sequence.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>
using namespace handtrack;
// calibrator's closing, in place
static void closeOutline(Observation& obs) {
  const int w = obs.camera.width, h = obs.camera.height;
  const int x0 = std::max(0, obs.roi.x - 2), y0 = std::max(0, obs.roi.y - 2);
  const int x1 = std::min(w, obs.roi.x + obs.roi.width + 2),
            y1 = std::min(h, obs.roi.y + obs.roi.height + 2);
  const int bw = x1 - x0, bh = y1 - y0;
  auto at = [&](int x, int y) { return (std::size_t)y * w + x; };
  cv::Mat hand(bh, bw, CV_8UC1), closed;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) hand.at<uchar>(y - y0, x - x0) = obs.depth[at(x, y)] > 0 ? 1 : 0;
  cv::morphologyEx(hand, closed, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8UC1), cv::Point(-1, -1),
                   1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<std::pair<std::size_t, float>> fill;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      if (hand.at<uchar>(y - y0, x - x0) || !closed.at<uchar>(y - y0, x - x0)) continue;
      double s = 0;
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          float d = obs.depth[at(xx, yy)];
          if (d > 0) {
            s += d;
            ++n;
          }
        }
      if (n) fill.emplace_back(at(x, y), (float)(s / n));
    }
  for (auto& [p, d] : fill) {
    obs.depth[p] = d;
    obs.skin[p] = 1;
  }
}
// ring fill: unread ring pixels (raw == 0) 8-adjacent to the hand, dithered at rate phi; mode 0 all
// ring, mode 1 only where a background reading lies within `reach` px, mode 2 only where none does.
static int ringFill(Observation& obs, const std::vector<float>& raw, double phi, int mode,
                    int reach) {
  const int w = obs.camera.width, h = obs.camera.height;
  auto at = [&](int x, int y) { return (std::size_t)y * w + x; };
  // any background reading in the ROI grown by 60 px?
  bool any_bg = false;
  for (int y = std::max(0, obs.roi.y - 60);
       y < std::min(h, obs.roi.y + obs.roi.height + 60) && !any_bg; ++y)
    for (int x = std::max(0, obs.roi.x - 60); x < std::min(w, obs.roi.x + obs.roi.width + 60); ++x)
      if (raw[at(x, y)] > 0 && !(obs.depth[at(x, y)] > 0)) {
        any_bg = true;
        break;
      }
  if (!any_bg) return 0;
  std::vector<std::pair<std::size_t, float>> fill;
  for (int y = std::max(1, obs.roi.y - 2); y < std::min(h - 1, obs.roi.y + obs.roi.height + 2); ++y)
    for (int x = std::max(1, obs.roi.x - 2); x < std::min(w - 1, obs.roi.x + obs.roi.width + 2);
         ++x) {
      const std::size_t q = at(x, y);
      if (obs.depth[q] > 0 || raw[q] > 0) continue;
      double s = 0;
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          float d = obs.depth[at(x + dx, y + dy)];
          if (d > 0) {
            s += d;
            ++n;
          }
        }
      if (!n) continue;
      bool bg_near = false;
      for (int dy = -reach; dy <= reach && !bg_near; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          std::size_t r = at(xx, yy);
          if (raw[r] > 0 && !(obs.depth[r] > 0)) {
            bg_near = true;
            break;
          }
        }
      if (mode == 1 && !bg_near) continue;
      if (mode == 2 && bg_near) continue;
      // dither: a fixed hash
      std::uint32_t hsh = (std::uint32_t)(x * 73856093u) ^ (std::uint32_t)(y * 19349663u);
      hsh ^= hsh >> 13;
      hsh *= 0x5bd1e995u;
      hsh ^= hsh >> 15;
      if ((hsh & 0xFFFF) / 65536.0 >= phi) continue;
      fill.emplace_back(q, (float)(s / n));
    }
  for (auto& [p, d] : fill) {
    obs.depth[p] = d;
    obs.skin[p] = 1;
  }
  return (int)fill.size();
}
int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::fprintf(stderr, "usage: %s SCALE SCENE PHI MODE [SEED]\n", argv[0]);
    return 2;
  }
  const double hand_scale = std::atof(argv[1]);
  const bool scene = std::atoi(argv[2]) != 0;
  const double phi = std::atof(argv[3]);
  const int mode = std::atoi(argv[4]);
  const int seed = argc > 5 ? std::atoi(argv[5]) : 1;
  ShapeParameters tp;
  tp.scale = hand_scale;
  const HandModel truth(tp.apply(HandDescription::defaultRight()));
  RendererOptions ro;
  ro.backend = RendererBackend::kCpu;
  ro.threads = 1;
  auto renderer = createRenderer(ro);
  synth::SequenceOptions so;
  so.frames = 120;
  so.seed = seed;
  if (scene) so.scene = synth::SceneOptions::all();
  synth::SyntheticSequence seq(truth, *renderer, so);
  ObservationBuilderOptions bo;
  bo.hand_length_mm = handLengthMm(truth);
  ObservationBuilder builder(bo);
  synth::SyntheticFrame f;
  Observation built;
  const int NS = 9;
  const double scales[NS] = {0.96, 0.97, 0.98, 0.99, 1.0, 1.01, 1.02, 1.03, 1.04};
  double eq1[NS] = {0};
  int frames = 0;
  double cover = 0, extra = 0;
  long filled = 0;
  for (int i = 0; i < seq.size(); i += 4) {
    seq.frame(i, f);
    Observation o = f.observation;
    std::vector<float> raw = f.observation.depth;
    if (scene) {
      const cv::Mat color(so.camera.height, so.camera.width, CV_8UC3, f.color_bgr.data());
      const cv::Mat depth(so.camera.height, so.camera.width, CV_32FC1, f.scene_depth.data());
      builder.build(color, depth, so.camera, built, HandPrior::fromPose(truth, f.truth), nullptr);
      o = built;
      raw = f.scene_depth;
    }
    if (o.roi.width <= 0) continue;
    closeOutline(o);
    if (phi > 0) filled += ringFill(o, raw, phi, mode, 2);
    // coverage vs the ideal silhouette
    long a = 0, b = 0, c = 0;
    for (std::size_t q = 0; q < o.skin.size(); ++q) {
      bool t = f.observation.skin[q], g = o.skin[q] && o.depth[q] > 0;
      a += t;
      b += t && g;
      c += g && !t;
    }
    cover += (double)b / a;
    extra += (double)c / a;
    ++frames;
    if (std::getenv("DUMP") && (i == 40 || i == 76 || i == 100)) {
      cv::Mat img(o.camera.height, o.camera.width, CV_8UC3, cv::Scalar(0, 0, 0));
      for (int y = 0; y < o.camera.height; ++y)
        for (int x = 0; x < o.camera.width; ++x) {
          std::size_t q = (std::size_t)y * o.camera.width + x;
          bool t = f.observation.skin[q], g = o.skin[q] && o.depth[q] > 0;
          cv::Vec3b col(0, 0, 0);
          if (raw[q] > 0 && !g) col = cv::Vec3b(60, 60, 60);
          if (t && g)
            col = cv::Vec3b(255, 255, 255);
          else if (t)
            col = cv::Vec3b(0, 0, 255);
          else if (g)
            col = cv::Vec3b(255, 128, 0);
          img.at<cv::Vec3b>(y, x) = col;
        }
      cv::Rect r(std::max(0, o.roi.x - 20), std::max(0, o.roi.y - 20), 0, 0);
      r.width = std::min(o.camera.width - r.x, o.roi.width + 40);
      r.height = std::min(o.camera.height - r.y, o.roi.height + 40);
      cv::Mat crop;
      cv::resize(img(r), crop, cv::Size(), 3, 3, cv::INTER_NEAREST);
      cv::imwrite(std::string(std::getenv("DUMP")) + "_" + std::to_string(i) + ".png", crop);
    }
    const ObservationTile tile = makeCoverageTile(o, 64, 64);
    for (int s = 0; s < NS; ++s) {
      ShapeParameters p;
      p.scale = hand_scale * scales[s];
      p.palm_width = p.palm_length = 1.0 / scales[s];
      for (auto& fl : p.finger_length) fl = 1.0 / scales[s];
      const HandModel m(p.apply(HandDescription::defaultRight()));
      Objective obj(m, *renderer, ObjectiveOptions{});
      obj.setObservation(tile);
      EnergyTerms t;
      obj.evaluateTerms(&f.truth, 1, &t);
      eq1[s] += t.total();
    }
  }
  // argmin by parabola through the 3 lowest around the min
  int k = 0;
  for (int s = 1; s < NS; ++s)
    if (eq1[s] < eq1[k]) k = s;
  double xm = scales[k];
  if (k > 0 && k < NS - 1) {
    double y0 = eq1[k - 1], y1 = eq1[k], y2 = eq1[k + 1];
    double den = y0 - 2 * y1 + y2;
    if (den > 0) xm = scales[k] + 0.01 * 0.5 * (y0 - y2) / den;
  }
  std::printf(
      "hand %.2f scene %d phi %.2f mode %d seed %d: cover %.2f%% extra %.2f%% filled/frame %.0f  "
      "radius-argmin %.4f  E(0.98,1,1.02) %.3f %.3f %.3f\n",
      hand_scale, scene, phi, mode, seed, 100 * cover / frames, 100 * extra / frames,
      (double)filled / frames, xm, eq1[2] / frames, eq1[4] / frames, eq1[6] / frames);
}
