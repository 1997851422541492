#include <gtest/gtest.h>

#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/calibration_store.hpp"
#include "io/format_error.hpp"
#include "io/gyro_calibration_json.hpp"
#include "sample_calibration.hpp"

namespace accelcal::io {
namespace {

Calibration numbered(int n) {
  Calibration c = testing::full_calibration(1.0 + n * 0.001);
  c.quality.predicted_rms_error_mg = n;
  return c;
}

// A gyro calibration with more than the reader uses (quality, a pair), so "unchanged" can fail.
GyroCalibration gyro_numbered(int n) {
  GyroCalibration g;
  g.input_units = GyroUnits::kCounts;
  g.matrix = Eigen::Matrix3d::Identity() * (1.0 + n * 0.01) / 65.5;
  g.matrix(0, 1) = 0.001 * n;
  g.bias = Eigen::Vector3d(10.0 * n, -20.0, 30.0);
  g.quality.residual_rms_deg = 0.1 * n;
  g.quality.pairs = 7;
  return g;
}

nlohmann::ordered_json gyro_object_of(const std::filesystem::path& file) {
  return nlohmann::ordered_json::parse(test::slurp(file)).value("gyro", nlohmann::ordered_json());
}

TEST(CalibrationStore, EmptyStoreLoadsNothingAndNoError) {
  test::TempDir dir;
  CalibrationStore store(dir.path() / "state");
  const auto r = store.load();
  EXPECT_FALSE(r.calibration.has_value());
  EXPECT_TRUE(r.error.empty());
  EXPECT_TRUE(store.history().empty());
}

TEST(CalibrationStore, ReplaceKeepsTheLastFewAndRestoresThem) {
  test::TempDir dir;
  CalibrationStore store(dir.path(), 3);
  for (int n = 1; n <= 6; ++n)
    store.replace(numbered(n), QualityGate::kPassed);
  EXPECT_EQ(store.load().calibration->quality.predicted_rms_error_mg, 6.0);
  const auto h = store.history();
  ASSERT_EQ(h.size(), 3u);  // 5, 4, 3 kept; 2 and 1 pruned
  for (std::size_t i = 0; i < h.size(); ++i) {
    EXPECT_EQ(h[i].number, i + 1);
    EXPECT_TRUE(h[i].error.empty()) << h[i].error;
    EXPECT_EQ(h[i].summary.predicted_rms_error_mg, 5.0 - static_cast<double>(i));
  }

  const Calibration restored = store.restore(2);  // the 4th
  EXPECT_EQ(restored.quality.predicted_rms_error_mg, 4.0);
  EXPECT_EQ(store.load().calibration->matrix, numbered(4).matrix);
  // The calibration it replaced (6) is now the most recent history entry: undoable.
  EXPECT_EQ(store.history().front().summary.predicted_rms_error_mg, 6.0);
  EXPECT_EQ(store.restore(1).quality.predicted_rms_error_mg, 6.0);
  EXPECT_THROW(store.restore(0), Error);
  EXPECT_THROW(store.restore(4), Error);
}

TEST(CalibrationStore, RefusesACalibrationThatFailedTheGate) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  store.replace(numbered(1), QualityGate::kPassed);
  const std::string before = test::slurp(store.current_path());
  EXPECT_THROW(store.replace(numbered(2), QualityGate::kRejected), Error);
  EXPECT_EQ(test::slurp(store.current_path()), before);
  EXPECT_TRUE(store.history().empty());
}

TEST(CalibrationStore, CorruptCurrentFileIsMovedAsideWithAClearError) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  store.replace(numbered(1), QualityGate::kPassed);
  const std::string text = calibration_to_text(numbered(2));
  const std::string bad = text.substr(0, text.size() - 40);  // truncated by a crash elsewhere
  test::spit(store.current_path(), bad);

  const auto r = store.load();
  EXPECT_FALSE(r.calibration.has_value());
  EXPECT_NE(r.error.find(store.current_path().string()), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("invalid JSON"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("moved aside"), std::string::npos) << r.error;
  EXPECT_FALSE(std::filesystem::exists(store.current_path()));
  ASSERT_TRUE(std::filesystem::exists(r.moved_aside_to));
  EXPECT_EQ(test::slurp(r.moved_aside_to), bad);  // kept byte for byte
  EXPECT_NE(r.moved_aside_to.filename().string().find("calibration.json.bad-"), std::string::npos);

  // The next load starts clean; a new calibration can be stored.
  EXPECT_TRUE(store.load().error.empty());
  store.replace(numbered(3), QualityGate::kPassed);
  EXPECT_EQ(store.load().calibration->quality.predicted_rms_error_mg, 3.0);
}

TEST(CalibrationStore, AHistoryEntryThatDoesNotLoadIsReportedAndNotRestored) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  store.replace(numbered(1), QualityGate::kPassed);
  store.replace(numbered(2), QualityGate::kPassed);
  const auto h = store.history();
  ASSERT_EQ(h.size(), 1u);
  // Break the history entry (it is a hard link of the old file: replace, don't edit in place).
  std::filesystem::remove(h[0].path);
  test::spit(h[0].path, "{\"format\": \"accelcal-calibration\", \"version\": 7}");
  EXPECT_NE(store.history()[0].error.find("unsupported version 7"), std::string::npos);
  const std::string before = test::slurp(store.current_path());
  EXPECT_THROW(store.restore(1), FormatError);
  EXPECT_EQ(test::slurp(store.current_path()), before);
}

TEST(CalibrationStore, StoredFileWithANumberNoDoubleHoldsIsMovedAside) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  std::string text = calibration_to_text(numbered(2));
  text.replace(text.find("\"bias\": ["), 9, "\"bias\": [1e400, ");
  test::spit(store.current_path(), text);
  const auto r = store.load();
  EXPECT_FALSE(r.calibration.has_value());
  EXPECT_NE(r.error.find("number overflow"), std::string::npos) << r.error;
  EXPECT_FALSE(std::filesystem::exists(store.current_path()));
  EXPECT_EQ(test::slurp(r.moved_aside_to), text);
}

// Issue 14: a session that solves the accelerometer only (gyro off, or its gyro solve
// rejected) must not erase the gyro calibration the file holds.
TEST(CalibrationStore, AnAccelerometerOnlyReplaceCarriesTheGyroObjectOverUnchanged) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  store.replace(numbered(1), gyro_numbered(1), QualityGate::kPassed);
  const nlohmann::ordered_json written = gyro_object_of(store.current_path());
  ASSERT_TRUE(written.is_object());
  EXPECT_EQ(load_gyro_calibration(store.current_path())->matrix, gyro_numbered(1).matrix);
  EXPECT_EQ(written.at("quality").at("residual_rms_deg").get<double>(), 0.1);

  const ReplaceOutcome outcome = store.replace(numbered(2), QualityGate::kPassed);
  EXPECT_TRUE(outcome.gyro_kept);
  EXPECT_TRUE(outcome.gyro_dropped.empty()) << outcome.gyro_dropped;
  EXPECT_EQ(store.load().calibration->quality.predicted_rms_error_mg, 2.0);
  EXPECT_EQ(gyro_object_of(store.current_path()), written);  // every field, in its order
  // A gyro solved with the accelerometer replaces it.
  store.replace(numbered(3), gyro_numbered(3), QualityGate::kPassed);
  EXPECT_EQ(load_gyro_calibration(store.current_path())->bias, gyro_numbered(3).bias);
  EXPECT_EQ(store.history().size(), 2u);
}

TEST(CalibrationStore, AReplaceOfAFileWithoutGyroWritesNone) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  EXPECT_FALSE(store.replace(numbered(1), QualityGate::kPassed).gyro_kept);  // nothing stored
  EXPECT_FALSE(store.replace(numbered(2), QualityGate::kPassed).gyro_kept);
  EXPECT_FALSE(gyro_object_of(store.current_path()).is_object());
  EXPECT_FALSE(load_gyro_calibration(store.current_path()).has_value());
}

TEST(CalibrationStore, RestoreBringsBackTheEntryWithItsOwnGyroOrNone) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  store.replace(numbered(1), QualityGate::kPassed);                    // no gyro
  store.replace(numbered(2), gyro_numbered(2), QualityGate::kPassed);  // history: 1
  const std::string with_gyro = test::slurp(store.current_path());
  store.replace(numbered(3), gyro_numbered(3), QualityGate::kPassed);  // history: 2, 1
  store.restore(1);  // numbered(2) with gyro_numbered(2), byte for byte
  EXPECT_EQ(test::slurp(store.current_path()), with_gyro);
  store.restore(3);  // numbered(1): no gyro, though the one it replaces has one
  EXPECT_EQ(store.load().calibration->quality.predicted_rms_error_mg, 1.0);
  EXPECT_FALSE(load_gyro_calibration(store.current_path()).has_value());
}

TEST(CalibrationStore, AnUnreadableGyroObjectIsNotCarriedOverAndStaysInTheHistory) {
  test::TempDir dir;
  CalibrationStore store(dir.path());
  nlohmann::ordered_json doc = calibration_to_json(numbered(1));
  doc["gyro"] = gyro_calibration_to_json(gyro_numbered(1));
  doc["gyro"]["matrix"] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // singular
  const std::string bad = json_to_text(doc);
  test::spit(store.current_path(), bad);
  const ReplaceOutcome outcome = store.replace(numbered(2), QualityGate::kPassed);
  EXPECT_FALSE(outcome.gyro_kept);
  EXPECT_NE(outcome.gyro_dropped.find("'gyro'"), std::string::npos) << outcome.gyro_dropped;
  EXPECT_NE(outcome.gyro_dropped.find("singular"), std::string::npos) << outcome.gyro_dropped;
  EXPECT_FALSE(gyro_object_of(store.current_path()).is_object());
  ASSERT_EQ(store.history().size(), 1u);
  EXPECT_EQ(test::slurp(store.history()[0].path), bad);
}

}  // namespace
}  // namespace accelcal::io
