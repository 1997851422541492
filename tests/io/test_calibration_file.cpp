#include <gtest/gtest.h>

#include <cmath>

#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/format_error.hpp"
#include "sample_calibration.hpp"

namespace accelcal::io {
namespace {

using test::slurp;
using test::spit;

TEST(CalibrationFile, SaveThenLoadGivesTheSameCalibration) {
  test::TempDir dir;
  const auto path = dir.path() / "cal.json";
  const Calibration c = testing::full_calibration();
  save_calibration(path, c);
  EXPECT_EQ(slurp(path), calibration_to_text(c));
  const Calibration back = load_calibration(path);
  EXPECT_EQ(back.matrix, c.matrix);
  EXPECT_EQ(back.covariance, c.covariance);
  EXPECT_EQ(test::count_entries(dir.path()), 1u);  // no temporary file left behind
}

TEST(CalibrationFile, FailedSaveLeavesTheOldFileUntouched) {
  test::TempDir dir;
  const auto path = dir.path() / "cal.json";
  save_calibration(path, testing::full_calibration());
  const std::string before = slurp(path);

  Calibration bad = testing::full_calibration(2.0);
  bad.bias.y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(save_calibration(path, bad), Error);
  EXPECT_EQ(slurp(path), before);

  // A rename that cannot happen (the target is a non-empty directory) after the temp file was
  // written: the error names the target and the temporary file is gone.
  const auto blocked = dir.path() / "blocked.json";
  std::filesystem::create_directory(blocked);
  spit(blocked / "keep", "x");
  try {
    write_file_atomically(blocked, "new content");
    FAIL() << "rename over a directory succeeded";
  } catch (const SystemError& e) {
    EXPECT_NE(std::string(e.what()).find("blocked.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(blocked / "keep"), "x");
  EXPECT_EQ(test::count_entries(dir.path()), 2u);  // cal.json and blocked.json only
}

TEST(CalibrationFile, SaveIntoAMissingDirectoryFailsNamingIt) {
  test::TempDir dir;
  try {
    save_calibration(dir.path() / "no" / "cal.json", testing::full_calibration());
    FAIL();
  } catch (const SystemError& e) {
    EXPECT_NE(std::string(e.what()).find("cal.json"), std::string::npos) << e.what();
  }
}

TEST(CalibrationFile, CorruptFilesNameTheFileAndThePlace) {
  test::TempDir dir;
  const auto path = dir.path() / "cal.json";
  const std::string good = calibration_to_text(testing::full_calibration());
  spit(path, good.substr(0, 200));  // truncated
  try {
    load_calibration(path);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.file(), path.string());
    EXPECT_GT(e.line(), 1u);
    EXPECT_GT(e.column(), 0u);
  }
  EXPECT_THROW(load_calibration(dir.path() / "absent.json"), SystemError);
}

}  // namespace
}  // namespace accelcal::io
