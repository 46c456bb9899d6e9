// make_scene_picture: renders one frame of a synthetic scene (synth/scene.hpp) and writes its
// colour image, depth (scene_depth, grey: near bright, no reading black) and labels (one
// colour per SceneLabel) side by side into a PNG; prints the time per scene frame over the
// first --frames frames. docs/scenes.md's picture comes from here:
//     make_scene_picture OUTPUT.png [FRAME [DISTANCE_MM [FRAMES [SCALE]]]]
// (defaults: frame 40, 500 mm, 60 timed frames, scale 1; docs/scenes.md uses scale 0.5).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <handtrack/handtrack.hpp>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 6) {
    std::cerr << "usage: make_scene_picture OUTPUT.png [FRAME [DISTANCE_MM [FRAMES [SCALE]]]]\n";
    return 2;
  }
  try {
    const int index = argc > 2 ? std::atoi(argv[2]) : 40;
    const double distance = argc > 3 ? std::atof(argv[3]) : 500.0;
    const int timed = argc > 4 ? std::atoi(argv[4]) : 60;
    const double scale = argc > 5 ? std::atof(argv[5]) : 1.0;
    if (index < 0 || distance < 200.0 || timed < 0 || !(scale > 0.0 && scale <= 1.0)) {
      std::cerr
          << "make_scene_picture: FRAME >= 0, DISTANCE_MM >= 200, FRAMES >= 0, SCALE in (0, 1]\n";
      return 2;
    }
    const handtrack::HandModel model;
    auto renderer = handtrack::createRenderer();
    handtrack::synth::SequenceOptions so;
    so.distance_mm = distance;
    so.scene = handtrack::synth::SceneOptions::all();
    handtrack::synth::SyntheticSequence seq(model, *renderer, so);
    handtrack::synth::SyntheticFrame f;
    seq.frame(0, f);  // warm: buffers
    std::vector<double> ms;
    for (int i = 0; i < std::min(timed, seq.size()); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      seq.frame(i, f);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    if (!ms.empty()) {
      std::printf("scene frame: median %.2f ms, max %.2f ms over %zu frames (%s)\n",
                  ms[ms.size() / 2], ms.back(), ms.size(), renderer->info().c_str());
    }
    seq.frame(index, f);
    const int w = so.camera.width, h = so.camera.height;
    const cv::Mat color(h, w, CV_8UC3, f.color_bgr.data());
    cv::Mat depth(h, w, CV_8UC3), labels(h, w, CV_8UC3);
    float zmin = 1e9F, zmax = 0.0F;
    for (float z : f.scene_depth) {
      if (z > 0.0F) zmin = std::min(zmin, z), zmax = std::max(zmax, z);
    }
    static const cv::Vec3b kColours[9] = {{0, 0, 0},       {60, 200, 255},  {40, 120, 240},
                                          {200, 120, 255}, {160, 70, 40},   {0, 255, 255},
                                          {80, 220, 80},   {140, 140, 140}, {120, 80, 200}};
    for (int p = 0; p < w * h; ++p) {
      const float z = f.scene_depth[static_cast<std::size_t>(p)];
      const auto g = static_cast<unsigned char>(
          z > 0.0F ? 255.0F - 200.0F * (z - zmin) / std::max(1.0F, zmax - zmin) : 0.0F);
      depth.at<cv::Vec3b>(p / w, p % w) = {g, g, g};
      labels.at<cv::Vec3b>(p / w, p % w) =
          kColours[f.scene_labels[static_cast<std::size_t>(p)] % 9];
    }
    cv::Mat out;
    cv::hconcat(std::vector<cv::Mat>{color, depth, labels}, out);
    if (scale < 1.0) cv::resize(out, out, cv::Size(), scale, scale, cv::INTER_AREA);
    if (!cv::imwrite(argv[1], out))
      throw handtrack::RuntimeError(std::string("cannot write ") + argv[1]);
    std::printf("wrote %s (frame %d at %.0f mm)\n", argv[1], index, distance);
  } catch (const std::exception& e) {
    std::cerr << "make_scene_picture: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
