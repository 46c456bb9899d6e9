// Fuzz target: SkinDetector::load (a skin model JSON, handtrack_track --skin-model). What loads
// must hold 64 x 64 probabilities in [0, 1] and detect skin on an image.
#include <cstddef>
#include <cstdint>

#include <opencv2/core.hpp>

#include <handtrack/skin_detector.hpp>

#include "fuzz_support.hpp"

using handtrack::SkinDetector;
using namespace handtrack::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = TempDir::write("skin_model.json", data, size);
  SkinDetector detector;
  if (!ownErrorsOnly([&] { detector = SkinDetector::load(path); })) return 0;
  const std::vector<float>& table = detector.table();
  check(table.size() == SkinDetector::kBins * SkinDetector::kBins, "table of the wrong size");
  for (float p : table) check(p >= 0.0F && p <= 1.0F, "table entry outside [0, 1]");
  // Every chrominance bin once: a 64 x 64 image of varied colours.
  cv::Mat image(64, 64, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<std::uint8_t>(4 * x), static_cast<std::uint8_t>(2 * (x + y)),
                    static_cast<std::uint8_t>(4 * y));
    }
  }
  cv::Mat mask;
  detector.detect(image, mask);
  check(mask.type() == CV_8UC1 && mask.size() == image.size(), "skin mask of the wrong type/size");
  return 0;
}
