// drawOverlay and OverlayDrawer: the model's parts over the colour frame where the model is and
// nowhere else, the depth view beside it, a drawer equal to the returning form and reusing its
// image, threads with their own drawers not mixing, depth-only frames drawn over a grey-scale view
// of their depth, and clear errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/overlay.hpp>
#include <handtrack/renderer.hpp>

#include "support/test_support.hpp"

namespace handtrack {
namespace {

struct Scene {
  HandModel model;
  HandPose pose = model.defaultPose();
  CameraIntrinsics camera = test::vgaCamera();
  cv::Mat color, depth;
  std::vector<float> model_depth;  // the whole model, rendered once
};

Scene makeScene(Renderer& renderer) {
  Scene s;
  s.pose.setPosition(Eigen::Vector3d(0, 0, 450));
  const int w = s.camera.width, h = s.camera.height;
  s.color = cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  s.model_depth.assign(static_cast<std::size_t>(w * h), 0.0F);
  const auto prims = s.model.primitives(s.pose);
  renderer.renderDepth(s.camera, prims.data(), prims.size(), s.model_depth.data());
  // The observed depth: the model's own, missing in the left half of the image.
  s.depth = cv::Mat(h, w, CV_32FC1, s.model_depth.data()).clone();
  s.depth(cv::Rect(0, 0, w / 2, h)).setTo(cv::Scalar(0));
  return s;
}

TEST(Overlay, PartsAreDrawnExactlyWhereTheModelIsAndTheDepthViewBesideIt) {
  const auto r = test::cpuRenderer();
  const Scene s = makeScene(*r);
  OverlayOptions o;
  o.alpha = 1.0;
  o.skeleton = false;
  const cv::Mat image = drawOverlay(*r, s.model, s.pose, s.camera, s.color, s.depth, "", o);
  const int w = s.camera.width, h = s.camera.height;
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.cols, 2 * w);
  ASSERT_EQ(image.rows, h);
  int covered = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool model = s.model_depth[static_cast<std::size_t>(y * w + x)] > 0.0F;
      const bool coloured = image.at<cv::Vec3b>(y, x) != cv::Vec3b(0, 0, 0);
      covered += model;
      ASSERT_EQ(coloured, model) << "pixel " << x << "," << y;
    }
  }
  EXPECT_GT(covered, 2000);
  // Depth view: black where there is no reading (the left half, and around the hand), colour
  // where there is one, the model's outline in white.
  EXPECT_EQ(image.at<cv::Vec3b>(h / 2, w + 10), cv::Vec3b(0, 0, 0));
  int white = 0, readings = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = w / 2; x < w; ++x) {
      const cv::Vec3b v = image.at<cv::Vec3b>(y, w + x);
      white += v == cv::Vec3b(255, 255, 255);
      readings += s.depth.at<float>(y, x) > 0.0F && v != cv::Vec3b(0, 0, 0);
    }
  }
  EXPECT_GT(white, 100);
  EXPECT_GT(readings, covered / 4);
  // Without the depth image there is no depth view.
  EXPECT_EQ(drawOverlay(*r, s.model, s.pose, s.camera, s.color).cols, w);
}

TEST(Overlay, TheDrawerEqualsTheReturningFormAndReusesItsImage) {
  const auto r = test::cpuRenderer();
  const Scene s = makeScene(*r);
  const cv::Mat expected = drawOverlay(*r, s.model, s.pose, s.camera, s.color, s.depth, "frame 3");
  cv::Mat out;
  OverlayDrawer drawer;
  drawer.draw(*r, s.model, s.pose, s.camera, s.color, s.depth, "frame 3", out);
  ASSERT_EQ(out.size(), expected.size());
  EXPECT_EQ(cv::norm(out, expected, cv::NORM_INF), 0.0);
  const uchar* buffer = out.data;
  HandPose moved = s.pose;
  moved.setPosition(Eigen::Vector3d(30, 0, 450));
  drawer.draw(*r, s.model, moved, s.camera, s.color, s.depth, "frame 4", out);
  EXPECT_EQ(out.data, buffer) << "the same size and type must reuse the image";
  EXPECT_GT(cv::norm(out, expected, cv::NORM_INF), 0.0);
  OverlayOptions no_view;
  no_view.depth_view = false;
  OverlayDrawer narrow(no_view);
  narrow.draw(*r, s.model, s.pose, s.camera, s.color, s.depth, "", out);
  EXPECT_EQ(out.cols, s.camera.width);  // no depth view: reallocated to the narrower size
  // A drawer moved from keeps working where it was moved to.
  OverlayDrawer moved_drawer = std::move(drawer);
  cv::Mat again;
  moved_drawer.draw(*r, s.model, s.pose, s.camera, s.color, s.depth, "frame 3", again);
  EXPECT_EQ(cv::norm(again, expected, cv::NORM_INF), 0.0);
}

TEST(Overlay, ThreadsDrawingAtOnceGetTheirOwnImages) {
  const auto r = test::cpuRenderer();
  const Scene s = makeScene(*r);
  HandPose other = s.pose;
  other.setPosition(Eigen::Vector3d(-40, 20, 500));
  const cv::Mat a = drawOverlay(*r, s.model, s.pose, s.camera, s.color, s.depth);
  const cv::Mat b = drawOverlay(*r, s.model, other, s.camera, s.color, s.depth);
  std::vector<cv::Mat> got(2);
  auto work = [&](int i) {
    const auto mine = test::cpuRenderer();
    for (int k = 0; k < 5; ++k) {
      got[static_cast<std::size_t>(i)] =
          drawOverlay(*mine, s.model, i == 0 ? s.pose : other, s.camera, s.color, s.depth);
    }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  EXPECT_EQ(cv::norm(got[0], a, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(got[1], b, cv::NORM_INF), 0.0);
}

// A depth-only frame (empty colour): the model over a grey-scale rendering of the depth, grey
// exactly where the model is not drawn, the depth view beside it as with colour.
TEST(Overlay, ADepthOnlyFrameIsDrawnOverAGreyScaleViewOfItsDepth) {
  const auto r = test::cpuRenderer();
  const Scene s = makeScene(*r);
  OverlayOptions o;
  o.alpha = 1.0;
  o.skeleton = false;
  o.depth_near_mm = 400.0;
  o.depth_far_mm = 500.0;
  const cv::Mat image = drawOverlay(*r, s.model, s.pose, s.camera, cv::Mat(), s.depth, "", o);
  const int w = s.camera.width, h = s.camera.height;
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.cols, 2 * w);
  int grey_readings = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool model = s.model_depth[static_cast<std::size_t>(y * w + x)] > 0.0F;
      const cv::Vec3b v = image.at<cv::Vec3b>(y, x);
      const bool grey = v[0] == v[1] && v[1] == v[2];
      if (model) {
        ASSERT_FALSE(grey) << "pixel " << x << "," << y << ": the model must be drawn in colour";
        continue;
      }
      ASSERT_TRUE(grey) << "pixel " << x << "," << y;
      const float z = s.depth.at<float>(y, x);
      if (z <= 0.0F) {
        ASSERT_EQ(v[0], 0) << "no reading must be black at " << x << "," << y;
      } else {
        const double expected = std::clamp(
            255.0 - (255.0 - 48.0) * (static_cast<double>(z) - 400.0) / 100.0, 48.0, 255.0);
        ASSERT_NEAR(v[0], expected, 1.0) << "pixel " << x << "," << y;
        ++grey_readings;
      }
    }
  }
  // The observed depth is the model's own, so every reading lies under the model: scene readings
  // behind and in front of the hand show their grey levels, holes stay black.
  EXPECT_EQ(grey_readings, 0);
  cv::Mat scene = s.depth.clone();
  scene.setTo(cv::Scalar(800.0), scene == 0.0);
  scene.at<float>(6, 5) = 400.0F;  // near: white
  scene.at<float>(7, 5) = 450.0F;  // halfway: (255 + 48) / 2
  scene.at<float>(8, 5) = 0.0F;    // a hole
  const cv::Mat with_scene = drawOverlay(*r, s.model, s.pose, s.camera, cv::Mat(), scene, "", o);
  EXPECT_EQ(with_scene.at<cv::Vec3b>(5, 5), cv::Vec3b(48, 48, 48));
  EXPECT_EQ(with_scene.at<cv::Vec3b>(6, 5), cv::Vec3b(255, 255, 255));
  EXPECT_NEAR(with_scene.at<cv::Vec3b>(7, 5)[1], 151.5, 1.0);
  EXPECT_EQ(with_scene.at<cv::Vec3b>(8, 5), cv::Vec3b(0, 0, 0));
  // The depth view matches the one drawn beside a colour frame.
  const cv::Mat coloured = drawOverlay(*r, s.model, s.pose, s.camera, s.color, s.depth, "", o);
  EXPECT_EQ(cv::norm(image(cv::Rect(w, 0, w, h)), coloured(cv::Rect(w, 0, w, h)), cv::NORM_INF),
            0.0);
  // Without the depth view: the grey-scale picture alone.
  OverlayOptions single = o;
  single.depth_view = false;
  const cv::Mat alone = drawOverlay(*r, s.model, s.pose, s.camera, cv::Mat(), s.depth, "", single);
  ASSERT_EQ(alone.cols, w);
  EXPECT_EQ(cv::norm(alone, image(cv::Rect(0, 0, w, h)), cv::NORM_INF), 0.0);
}

TEST(Overlay, BadInputsAreClearErrors) {
  const auto r = test::cpuRenderer();
  Scene s = makeScene(*r);
  auto message = [&](auto&& call) {
    try {
      call();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const cv::Mat gray(s.camera.height, s.camera.width, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(message([&] { drawOverlay(*r, s.model, s.pose, s.camera, gray); }).find("colour image"),
            std::string::npos);
  const cv::Mat small(10, 10, CV_32FC1, cv::Scalar(0));
  EXPECT_NE(message([&] {
              drawOverlay(*r, s.model, s.pose, s.camera, s.color, small);
            }).find("depth image"),
            std::string::npos);
  EXPECT_NE(message([&] {
              drawOverlay(*r, s.model, s.pose, s.camera, cv::Mat(), cv::Mat());
            }).find("both empty"),
            std::string::npos);
  EXPECT_NE(message([&] {
              drawOverlay(*r, s.model, s.pose, s.camera, cv::Mat(), small);
            }).find("depth image"),
            std::string::npos);
  OverlayOptions o;
  o.alpha = 2.0;
  EXPECT_EQ(message([&] { drawOverlay(*r, s.model, s.pose, s.camera, s.color, {}, {}, o); }),
            "OverlayOptions::alpha must be in [0, 1], got 2");
  EXPECT_EQ(message([&] { OverlayDrawer{o}; }), "OverlayOptions::alpha must be in [0, 1], got 2");
  OverlayOptions far;
  far.depth_far_mm = std::numeric_limits<double>::infinity();
  EXPECT_NE(message([&] { far.validate(); }).find("OverlayOptions::depth_far_mm"),
            std::string::npos);
  OverlayOptions no_depth;
  no_depth.depth_view = false;
  cv::Mat shared = s.color;
  EXPECT_NE(message([&] {
              OverlayDrawer(no_depth).draw(*r, s.model, s.pose, s.camera, s.color, cv::Mat(), "",
                                           shared);
            }).find("must not share"),
            std::string::npos);
}

}  // namespace
}  // namespace handtrack
