#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <handtrack/errors.hpp>
#include <handtrack/hand_description.hpp>
#include <handtrack/hand_model.hpp>

namespace handtrack {
namespace {

std::string messageOf(const std::string& json) {
  try {
    (void)HandDescription::fromJson(json);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(HandDescription, JsonRoundTripsExactly) {
  HandDescription d = HandDescription::defaultRight();
  // Values without a short decimal form must survive too.
  d.scale = 1.0 / 3.0;
  d.fingers[2].lengths[1] = 31.4159265358979;
  d.bounds.lower[0] = -1234.56789012345;
  const HandDescription back = HandDescription::fromJson(d.toJson());
  EXPECT_TRUE(back == d);
  EXPECT_EQ(back.toJson(), d.toJson());
  const HandDescription left = HandDescription::fromJson(HandDescription::defaultLeft().toJson());
  EXPECT_EQ(left.handedness, Handedness::kLeft);
  EXPECT_TRUE(left == HandDescription::defaultLeft());
}

TEST(HandDescription, FileRoundTrip) {
  const std::string path = ::testing::TempDir() + "handtrack_description_test.json";
  HandDescription d = HandDescription::defaultLeft();
  d.scale = 0.9;
  d.save(path);
  EXPECT_TRUE(HandDescription::load(path) == d);
  std::remove(path.c_str());
  EXPECT_THROW(HandDescription::load(path), RuntimeError);
  EXPECT_THROW(d.save("/nonexistent-folder/x.json"), std::runtime_error);
}

TEST(HandDescription, MalformedJsonIsReported) {
  EXPECT_NE(messageOf("{not json").find("malformed JSON"), std::string::npos);
  EXPECT_NE(messageOf("[1, 2]").find("object"), std::string::npos);
}

TEST(HandDescription, MissingAndWrongFieldsAreNamed) {
  const std::string good = HandDescription::defaultRight().toJson();
  auto without = [&](const std::string& key) {
    std::string s = good;
    const auto pos = s.find("\"" + key + "\"");
    EXPECT_NE(pos, std::string::npos) << key;
    s.replace(pos, key.size() + 2, "\"x_" + key + "\"");
    return s;
  };
  EXPECT_NE(messageOf(without("scale")).find("'scale' is missing"), std::string::npos)
      << messageOf(without("scale"));
  EXPECT_NE(messageOf(without("cap_length")).find("palm.cap_length"), std::string::npos);
  EXPECT_NE(messageOf(without("pinky")).find("fingers.pinky"), std::string::npos);
  EXPECT_NE(messageOf(without("upper")).find("bounds.upper"), std::string::npos);

  std::string wrong = good;
  wrong.replace(wrong.find("\"right\""), 7, "\"middle\"");
  EXPECT_NE(messageOf(wrong).find("handedness"), std::string::npos);

  std::string short_radii = good;
  const auto pos = short_radii.find("\"radii\"");
  short_radii.replace(pos, 7, "\"radii\": [1, 2], \"x_radii\"");
  EXPECT_NE(messageOf(short_radii).find("array of 4 numbers"), std::string::npos)
      << messageOf(short_radii);
}

TEST(HandDescription, InconsistentDescriptionsAreRejectedByTheModel) {
  HandDescription d = HandDescription::defaultRight();
  d.fingers[1].lengths[0] = -3.0;
  try {
    HandModel m(d);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("fingers.index.lengths"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-3"), std::string::npos) << e.what();
  }
  d = HandDescription::defaultRight();
  d.bounds.lower[HandPose::index(Finger::kMiddle, FingerAngle::kBaseFlexion)] = 2.0;
  try {
    HandModel m(d);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("middle_base_flexion"), std::string::npos) << e.what();
  }
  d = HandDescription::defaultRight();
  d.scale = 0.0;
  EXPECT_THROW(HandModel{d}, InvalidArgument);
}

}  // namespace
}  // namespace handtrack
