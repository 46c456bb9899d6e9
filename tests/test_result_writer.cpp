// io::ResultWriter (handtrack/io/result_writer.hpp, docs/output.md): what it writes in JSON Lines
// and CSV (fields, order, units, extra fields, numbers that read back exactly, missing
// keypoints), one whole line per record, moves, close(), and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <handtrack/errors.hpp>
#include <handtrack/hand_model.hpp>
#include <handtrack/io/result_writer.hpp>

#include "support/files.hpp"

namespace handtrack::io {
namespace {

namespace fs = std::filesystem;

TrackResult sampleResult(std::int64_t frame) {
  TrackResult r;
  r.frame = frame;
  r.state = TrackerState::kTracking;
  r.confidence = 0.8125;
  r.energy = 5.1 + static_cast<double>(frame);
  r.pose = HandPose();
  r.pose[0] = 3.25;
  r.pose[2] = 501.7;
  r.keypoints = HandModel().keypoints(r.pose);
  return r;
}

std::vector<std::string> lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& row) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(row);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!row.empty() && row.back() == ',') cells.emplace_back();
  return cells;
}

class ResultWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() /
            ("handtrack_results_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(ResultWriterTest, FormatNamesParseAndUnknownOnesListTheValidOnes) {
  EXPECT_EQ(parseResultFormat("jsonl"), ResultFormat::kJsonLines);
  EXPECT_EQ(parseResultFormat("csv"), ResultFormat::kCsv);
  try {
    parseResultFormat("xml");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'xml'"), std::string::npos) << what;
    EXPECT_NE(what.find("jsonl"), std::string::npos) << what;
    EXPECT_NE(what.find("csv"), std::string::npos) << what;
  }
}

TEST_F(ResultWriterTest, JsonLinesHoldOneWholeRecordPerFrameWithUnitsAndExtraFields) {
  const fs::path path = root_ / "track.jsonl";
  {
    ResultWriter writer(path.string(), ResultFormat::kJsonLines);
    EXPECT_EQ(writer.path(), path.string());
    EXPECT_EQ(writer.records(), 0);
    writer.write(sampleResult(0), 0.0);
    writer.write(sampleResult(1), 1.0 / 30.0, {{"delta_mm", 7.5}});
    EXPECT_EQ(writer.records(), 2);
    // Each record is on disk as soon as write() returns.
    EXPECT_EQ(lines(path).size(), 2U);
    writer.close();
  }
  const std::string text = test::readFile(path);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const std::vector<std::string> records = lines(path);
  ASSERT_EQ(records.size(), 2U);
  for (std::size_t i = 0; i < records.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    const TrackResult expected = sampleResult(static_cast<std::int64_t>(i));
    EXPECT_EQ(records[i],
              ResultWriter::jsonLine(expected, i == 0 ? 0.0 : 1.0 / 30.0,
                                     i == 0 ? std::map<std::string, double>{}
                                            : std::map<std::string, double>{{"delta_mm", 7.5}}));
    const nlohmann::json j = nlohmann::json::parse(records[i]);
    EXPECT_EQ(j["frame"], static_cast<int>(i));
    EXPECT_EQ(j["state"], "tracking");
    EXPECT_EQ(j["confidence"].get<double>(), 0.8125);
    EXPECT_EQ(j["energy"].get<double>(), expected.energy);
    EXPECT_EQ(j["timestamp_s"].get<double>(), i == 0 ? 0.0 : 1.0 / 30.0);
    ASSERT_EQ(j["pose"].size(), static_cast<std::size_t>(HandPose::kNumParameters));
    EXPECT_EQ(j["pose"]["position_x"].get<double>(), 3.25);
    EXPECT_EQ(j["pose"]["position_z"].get<double>(), 501.7);
    ASSERT_EQ(j["keypoints"].size(), static_cast<std::size_t>(HandModel::kNumKeypoints));
    EXPECT_EQ(j["keypoints"][0]["name"], "wrist");
    EXPECT_EQ(j["keypoints"][0]["xyz_mm"][2].get<float>(), expected.keypoints[0].z());
    EXPECT_EQ(j["units"]["length"], "mm");
    EXPECT_EQ(j["units"]["angle"], "rad");
    EXPECT_EQ(j.contains("delta_mm"), i == 1);
    if (i == 1) {
      EXPECT_EQ(j["delta_mm"].get<double>(), 7.5);
    }
  }
}

TEST_F(ResultWriterTest, CsvHasTheHeaderThenOneRowPerFrameWithNumbersThatReadBack) {
  const fs::path path = root_ / "track.csv";
  TrackResult no_keypoints = sampleResult(1);
  no_keypoints.state = TrackerState::kNoHand;
  no_keypoints.keypoints.clear();
  {
    ResultWriter writer(path.string(), ResultFormat::kCsv);
    writer.write(sampleResult(0), 0.1);
    writer.write(no_keypoints, 0.2, {{"ignored_in_csv", 1.0}});
  }  // the destructor closes
  const std::vector<std::string> rows = lines(path);
  ASSERT_EQ(rows.size(), 3U);
  EXPECT_EQ(rows[0], ResultWriter::csvHeader());
  const std::vector<std::string> header = split(rows[0]);
  const std::size_t columns = 5 + HandPose::kNumParameters + 3 * HandModel::kNumKeypoints;
  ASSERT_EQ(header.size(), columns);
  EXPECT_EQ(header[0], "frame");
  EXPECT_EQ(header[1], "timestamp_s");
  EXPECT_EQ(header[2], "state");
  EXPECT_EQ(header[5], HandPose::parameterName(0));
  EXPECT_EQ(header[5 + HandPose::kNumParameters], "wrist_x_mm");
  EXPECT_EQ(header.back(), HandModel::keypointName(HandModel::kNumKeypoints - 1) + "_z_mm");

  const std::vector<std::string> first = split(rows[1]);
  ASSERT_EQ(first.size(), columns);
  EXPECT_EQ(first[0], "0");
  EXPECT_EQ(std::stod(first[1]), 0.1);
  EXPECT_EQ(first[2], "tracking");
  EXPECT_EQ(std::stod(first[3]), 0.8125);
  EXPECT_EQ(std::stod(first[5]), 3.25);
  EXPECT_EQ(std::stof(first[5 + HandPose::kNumParameters + 2]), sampleResult(0).keypoints[0].z());
  // Without keypoints the row keeps its columns, empty.
  const std::vector<std::string> second = split(rows[2]);
  ASSERT_EQ(second.size(), columns);
  EXPECT_EQ(second[2], "no_hand");
  EXPECT_EQ(second[5 + HandPose::kNumParameters], "");
  EXPECT_EQ(second.back(), "");
  EXPECT_EQ(rows[2], ResultWriter::csvRow(no_keypoints, 0.2));
}

TEST_F(ResultWriterTest, MovesTheOpenFileAndClosesOnce) {
  const fs::path path = root_ / "moved.jsonl";
  ResultWriter a(path.string(), ResultFormat::kJsonLines);
  a.write(sampleResult(0), 0.0);
  ResultWriter b(std::move(a));
  EXPECT_EQ(b.path(), path.string());
  EXPECT_EQ(b.records(), 1);
  b.write(sampleResult(1), 0.5);
  b.close();
  b.close();  // idempotent
  EXPECT_EQ(lines(path).size(), 2U);
  // NOLINTNEXTLINE(bugprone-use-after-move): the moved-from writer's state is specified
  EXPECT_EQ(a.path(), "");
  EXPECT_THROW(a.write(sampleResult(2), 1.0), InvalidArgument);
}

TEST_F(ResultWriterTest, ErrorsNameTheFile) {
  const std::string unwritable = (root_ / "no_such_folder" / "track.jsonl").string();
  try {
    ResultWriter writer(unwritable, ResultFormat::kJsonLines);
    FAIL() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot write '" + unwritable + "'"), std::string::npos) << what;
  }
  const fs::path path = root_ / "closed.jsonl";
  ResultWriter writer(path.string(), ResultFormat::kJsonLines);
  writer.close();
  try {
    writer.write(sampleResult(0), 0.0);
    FAIL() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("already closed"), std::string::npos) << what;
  }
  // A full device: the write fails and says so (Linux's /dev/full).
  if (fs::exists("/dev/full")) {
    ResultWriter full("/dev/full", ResultFormat::kJsonLines);
    try {
      full.write(sampleResult(0), 0.0);
      FAIL() << "expected RuntimeError";
    } catch (const RuntimeError& e) {
      EXPECT_NE(std::string(e.what()).find("writing '/dev/full' failed"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace handtrack::io
