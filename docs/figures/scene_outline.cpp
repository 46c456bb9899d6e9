// Draws docs/images/calibration_scene_outline.png (docs/calibration.md, "Session 10"): where the
// realistic scene's hand silhouette loses pixels before the calibrator sees it, and what a 3 × 3
// closing (the calibrator's) and a 5 × 5 closing of the pixels without a reading (measured, not
// used) give back. The default hand, SceneOptions::all(), seed 1, frames 60, 90 and 105, each
// built by ObservationBuilder as the shape experiment does; the truth is the clean frame's mask.
// Not built by CMake; from the repository root after building build/ (one command line):
//   g++ -O2 -std=c++17 -Iinclude -Ibuild/include -I/usr/include/eigen3 -I/usr/include/opencv4
//   docs/figures/scene_outline.cpp build/src/libhandtrack.a -lopencv_imgproc -lopencv_imgcodecs
//   -lopencv_core -lEGL -lpthread -o /tmp/scene_outline && /tmp/scene_outline
#include <handtrack/handtrack.hpp>
#include <handtrack/synth/scene.hpp>
#include <handtrack/synth/sequence.hpp>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
namespace ht = handtrack;
int main() {
  const int k = 5;
  std::vector<cv::Mat> crops;
  ht::HandModel m;
  ht::RendererOptions ro;
  ro.backend = ht::RendererBackend::kCpu;
  auto r = ht::createRenderer(ro);
  ht::synth::SequenceOptions so;
  so.frames = 120;
  so.seed = 1;
  so.scene = ht::synth::SceneOptions::all();
  ht::synth::SyntheticSequence seq(m, *r, so);
  ht::ObservationBuilder builder{ht::ObservationBuilderOptions{}};
  ht::Tracker tracker(m, ht::TrackerOptions());
  ht::synth::SyntheticFrame fr;
  ht::Observation b;
  const auto& cam = so.camera;
  const int w = cam.width, h = cam.height;
  for (int fi : {60, 90, 105}) {
    seq.frame(fi, fr);
    tracker.reset(fr.truth);
    cv::Mat color(h, w, CV_8UC3, fr.color_bgr.data()), depth(h, w, CV_32FC1, fr.scene_depth.data());
    builder.build(color, depth, cam, b, tracker.handPrior(), nullptr);
    cv::Mat hand(h, w, CV_8UC1), cl, c3;
    for (int p = 0; p < w * h; ++p) hand.data[p] = b.depth[p] > 0 ? 1 : 0;
    cv::morphologyEx(hand, cl, cv::MORPH_CLOSE, cv::Mat::ones(k, k, CV_8UC1), cv::Point(-1, -1), 1,
                     cv::BORDER_CONSTANT, 0);
    cv::morphologyEx(hand, c3, cv::MORPH_CLOSE, cv::Mat::ones(3, 3, CV_8UC1), cv::Point(-1, -1), 1,
                     cv::BORDER_CONSTANT, 0);
    cv::Mat vis(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int p = 0; p < w * h; ++p) {
      bool t = fr.observation.skin[p];
      bool hd = hand.data[p];
      bool f3 = c3.data[p] && !hd;
      bool fk = cl.data[p] && !hd && fr.scene_depth[p] <= 0;
      cv::Vec3b& v = vis.at<cv::Vec3b>(p / w, p % w);
      if (hd)
        v = t ? cv::Vec3b(200, 200, 200)
              : cv::Vec3b(0, 200, 200);  // kept: grey (yellow if not truth)
      else if (f3)
        v = t ? cv::Vec3b(0, 255, 0) : cv::Vec3b(255, 0, 255);  // 3x3 fill: green ok, magenta wrong
      else if (fk)
        v = t ? cv::Vec3b(255, 255, 0)
              : cv::Vec3b(255, 0, 0);  // kxk restricted fill: cyan ok, blue wrong
      else if (t)
        v = cv::Vec3b(0, 0, 255);  // missed: red
    }
    cv::Rect roi(fr.observation.roi.x, fr.observation.roi.y, fr.observation.roi.width,
                 fr.observation.roi.height);
    roi = roi & cv::Rect(0, 0, w, h);
    cv::Mat crop = cv::Mat(250, 210, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::Mat c = vis(roi).clone();
    c = c(cv::Rect(0, 0, std::min(c.cols, 210), std::min(c.rows, 250)));
    c.copyTo(crop(cv::Rect(0, 0, c.cols, c.rows)));
    cv::resize(crop, crop, cv::Size(), 2, 2, cv::INTER_NEAREST);
    cv::putText(crop, "frame " + std::to_string(fi), cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX,
                0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    crops.push_back(crop);
  }
  cv::Mat row;
  cv::hconcat(crops, row);
  cv::Mat legend(64, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  struct L {
    const char* t;
    cv::Vec3b c;
  };
  L ls[] = {{"kept reading", {200, 200, 200}},          {"3x3 closing: hand", {0, 255, 0}},
            {"3x3 closing: not hand", {255, 0, 255}},   {"hand, missed", {0, 0, 255}},
            {"5x5, unread only: hand", {255, 255, 0}},  {"5x5, unread only: not hand", {255, 0, 0}},
            {"kept, not hand (forearm)", {0, 200, 200}}};
  for (int i = 0; i < 7; ++i) {
    int x = 10 + (i % 4) * (row.cols / 4), y = 10 + (i / 4) * 28;
    cv::rectangle(legend, cv::Rect(x, y, 16, 16), cv::Scalar(ls[i].c[0], ls[i].c[1], ls[i].c[2]),
                  cv::FILLED);
    cv::rectangle(legend, cv::Rect(x, y, 16, 16), cv::Scalar(0, 0, 0));
    cv::putText(legend, ls[i].t, cv::Point(x + 22, y + 13), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::Mat out;
  cv::vconcat(row, legend, out);
  cv::imwrite("docs/images/calibration_scene_outline.png", out);
  std::cout << "wrote docs/images/calibration_scene_outline.png\n";
}
