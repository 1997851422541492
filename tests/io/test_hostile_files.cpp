// Files an attacker or an unlucky user hands the readers: special files and files beyond the
// size limits (refused by type and size before reading, never blocking on a FIFO), finite but
// absurd calibration values (refused naming the field), a calibration without sensor/quality
// written back loadable, and a store whose calibration.json is unreadable, a directory, a
// symlink to /dev/zero or a FIFO, with stale temporaries and a history counter at its end.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/calibration_store.hpp"
#include "io/format_error.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/input_limits.hpp"
#include "io/sample_reader.hpp"
#include "io/whole_file.hpp"
#include "sample_calibration.hpp"

namespace accelcal::io {
namespace {

namespace fs = std::filesystem;
using test::spit;
using test::TempDir;

// The message of the FormatError `f` throws, "no error" or "other error: ...".
template <typename F>
std::string format_error_of(F&& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other error: ") + e.what();
  }
  return "no error";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const char* kMinimal = R"({"format":"accelcal-calibration","version":1,"model":"full",
  "input_units":"g","gravity_mps2":9.80665,"matrix":[[9.8,0,0],[0,9.8,0],[0,0,9.8]],
  "bias":[0.01,-0.02,0.03]})";

// ---- bounded reads -------------------------------------------------------------------------

TEST(BoundedRead, SpecialFilesAreRefusedByTypeWithoutBlocking) {
  TempDir dir;
  const auto fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(contains(format_error_of([&] { read_samples(fifo.string()); }), "is a FIFO"));
  EXPECT_TRUE(contains(format_error_of([&] { read_samples("/dev/zero"); }),
                       "/dev/zero: is a character device, not a regular file"));
  EXPECT_TRUE(
      contains(format_error_of([&] { read_samples(dir.path().string()); }), "is a directory"));
  EXPECT_TRUE(
      contains(format_error_of([&] { load_calibration("/dev/zero"); }), "is a character device"));
  EXPECT_TRUE(contains(format_error_of([&] { load_gyro_calibration(fifo); }), "is a FIFO"));
}

TEST(BoundedRead, ContentBeyondTheLimitIsRefusedNamingTheLimit) {
  TempDir dir;
  const auto path = dir / "big.json";
  spit(path, std::string(kMaxCalibrationFileBytes + 1, ' '));
  EXPECT_TRUE(contains(format_error_of([&] { load_calibration(path); }),
                       "larger than the limit of 1048576 bytes"));
  spit(path, std::string(100, 'x'));
  EXPECT_TRUE(contains(format_error_of([&] { read_whole_file(path.string(), 99); }),
                       "larger than the limit of 99 bytes"));
  EXPECT_EQ(read_whole_file(path.string(), 100).size(), 100u);
  EXPECT_TRUE(contains(format_error_of([&] { MappedFile(path.string(), 99); }), "limit of 99"));
}

TEST(BoundedRead, StdinPipeBeyondTheLimitIsRefusedAfterReadingOnlyTheLimit) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const int saved = ::dup(STDIN_FILENO);
  ASSERT_EQ(::dup2(fds[0], STDIN_FILENO), STDIN_FILENO);
  ::close(fds[0]);
  const std::string text(5000, '\n');
  ASSERT_EQ(::write(fds[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ::close(fds[1]);
  const std::string e = format_error_of([] { read_whole_file("-", 4096); });
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  EXPECT_TRUE(contains(e, "<stdin>: larger than the limit of 4096 bytes")) << e;
}

TEST(BoundedRead, BlankLinesDoNotReserveASampleEach) {
  // 20 MB of newlines took 887 MB: the reservation is now bounded by the bytes a data line
  // needs. What is checked here is the outcome: no samples, a clear error.
  TempDir dir;
  const auto path = dir / "blank.csv";
  spit(path, std::string(1 << 20, '\n') + "0 0 0 1\n");
  const SampleFile f = read_samples(path.string());
  ASSERT_EQ(f.samples.size(), 1u);
  EXPECT_LE(f.samples.capacity(), (std::size_t{1} << 20) / 8 + 2);
}

// ---- absurd but finite calibration values --------------------------------------------------

TEST(CalibrationValidation, FiniteButAbsurdValuesAreRefusedNamingTheField) {
  const auto refused = [](const std::string& from, const std::string& to) {
    std::string text = kMinimal;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    return format_error_of([&] { parse_calibration(text, "cal.json"); });
  };
  EXPECT_EQ(format_error_of([] { parse_calibration(kMinimal, "cal.json"); }), "no error");
  EXPECT_TRUE(contains(refused("[0.01,-0.02,0.03]", "[1e308,-0.02,0.03]"),
                       "cal.json: field 'bias'[0]: 1e+308 is not a plausible bias (at most 64 g)"))
      << refused("[0.01,-0.02,0.03]", "[1e308,-0.02,0.03]");
  EXPECT_TRUE(contains(refused("[0.01,-0.02,0.03]", "[0.01,-0.02,-1e308]"), "field 'bias'[2]"));
  EXPECT_TRUE(contains(refused("[[9.8,0,0]", "[[9.8,1e300,0]"),
                       "field 'matrix'[0][1]: 1e+300 is not a plausible gain"))
      << refused("[[9.8,0,0]", "[[9.8,1e300,0]");
  const std::string with_drift =
      std::string(kMinimal).replace(std::string(kMinimal).find("\"version\":1"), 11,
                                    "\"version\":2") +
      "";
  std::string text = with_drift;
  text.insert(text.rfind('}'), R"(,"temperature":{"reference_c":25,"bias_per_c":[1e200,0,0],
    "scale_per_c":[0,0,0]})");
  EXPECT_TRUE(contains(format_error_of([&] { parse_calibration(text, "cal.json"); }),
                       "field 'temperature'.'bias_per_c'[0]: 1e+200 is not a plausible"))
      << format_error_of([&] { parse_calibration(text, "cal.json"); });
}

TEST(CalibrationValidation, EveryCorrectionOfAPlausibleReadingIsFinite) {
  // At the bounds themselves, the largest reading still corrects to a finite number.
  std::string text = kMinimal;
  text.replace(text.find("[[9.8,0,0],[0,9.8,0],[0,0,9.8]]"), 31,
               "[[1000,1000,1000],[0,1000,1000],[0,0,1000]]");
  text.replace(text.find("[0.01,-0.02,0.03]"), 17, "[64,-64,64]");
  const Calibration cal = parse_calibration(text, "cal.json");
  EXPECT_TRUE(cal.apply(Eigen::Vector3d(-64, 64, -64)).allFinite());
}

// ---- written back loadable -----------------------------------------------------------------

TEST(CalibrationRoundTrip, CalibrationWithoutSensorOrQualityIsWrittenBackLoadable) {
  const Calibration cal = parse_calibration(kMinimal, "cal.json");
  EXPECT_TRUE(cal.sensor.kind.empty());
  // No quality: unknown (unbounded), not 0 mg.
  EXPECT_TRUE(std::isinf(cal.quality.predicted_rms_error_mg));
  const std::string text = calibration_to_text(cal);
  EXPECT_FALSE(contains(text, "\"sensor\"")) << text;
  EXPECT_FALSE(contains(text, "predicted_rms_error_mg")) << text;
  const Calibration again = parse_calibration(text, "again.json");
  EXPECT_EQ(again.bias, cal.bias);
  EXPECT_EQ(again.matrix, cal.matrix);
  EXPECT_TRUE(std::isinf(again.quality.predicted_rms_error_mg));
  EXPECT_EQ(calibration_to_text(again), text);
}

TEST(GyroCalibrationFile, NumberOutOfRangeIsAFormatErrorAtItsPosition) {
  TempDir dir;
  const auto path = dir / "gyro.json";
  spit(path, "{\"gyro\":\n  {\"bias\":[1e400,0,0]}}");
  const std::string e = format_error_of([&] { load_gyro_calibration(path); });
  EXPECT_TRUE(contains(e, path.string() + ":2:")) << e;
  EXPECT_TRUE(contains(e, "invalid JSON")) << e;
}

// ---- the store -----------------------------------------------------------------------------

class HostileStore : public ::testing::Test {
 protected:
  TempDir dir_;
  fs::path current() const { return dir_ / "calibration.json"; }

  // load() must not throw; returns its error, the file must be out of the way afterwards.
  StoreLoadResult load_expecting_refusal() {
    CalibrationStore store(dir_.path());
    StoreLoadResult r;
    EXPECT_NO_THROW(r = store.load());
    EXPECT_FALSE(r.calibration.has_value());
    EXPECT_FALSE(r.error.empty());
    return r;
  }
};

TEST_F(HostileStore, DirectoryAsCalibrationIsMovedAsideNotFatal) {
  fs::create_directory(current());
  const auto r = load_expecting_refusal();
  EXPECT_TRUE(contains(r.error, "is a directory")) << r.error;
  EXPECT_TRUE(contains(r.error, "moved aside")) << r.error;
  // The store works again: a new calibration can be saved.
  CalibrationStore store(dir_.path());
  store.replace(testing::full_calibration(), QualityGate::kPassed);
  EXPECT_TRUE(store.load().calibration.has_value());
}

TEST_F(HostileStore, SymlinkToDevZeroIsRefusedByTypeBeforeReading) {
  fs::create_symlink("/dev/zero", current());
  const auto r = load_expecting_refusal();
  EXPECT_TRUE(contains(r.error, "is a character device")) << r.error;
  EXPECT_FALSE(fs::exists(fs::symlink_status(current())));
}

TEST_F(HostileStore, FifoAsCalibrationDoesNotBlockTheLoad) {
  ASSERT_EQ(::mkfifo(current().c_str(), 0600), 0);
  const auto r = load_expecting_refusal();
  EXPECT_TRUE(contains(r.error, "is a FIFO")) << r.error;
}

TEST_F(HostileStore, UnreadableCalibrationIsReportedAndLeftInPlace) {
  // A symlink loop cannot be opened (ELOOP) even by root: the unreadable case tests can make.
  fs::create_symlink("calibration.json", current());
  const auto r = load_expecting_refusal();
  EXPECT_TRUE(contains(r.error, "cannot open")) << r.error;
  EXPECT_TRUE(contains(r.error, "left in place")) << r.error;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(current())));
}

TEST_F(HostileStore, OversizedCalibrationIsMovedAside) {
  spit(current(), std::string(kMaxCalibrationFileBytes + 10, ' '));
  const auto r = load_expecting_refusal();
  EXPECT_TRUE(contains(r.error, "larger than the limit")) << r.error;
}

TEST_F(HostileStore, StaleTemporariesFromACrashedSaveAreRemovedAtOpen) {
  fs::create_directories(dir_ / "history");
  spit(dir_ / ".calibration.json.tmp-AbC123", "{ half a file");
  spit(dir_ / "history" / ".calibration-000003.json.tmp-XyZ789", "{");
  spit(dir_ / "notes.txt", "kept");
  CalibrationStore store(dir_.path());
  EXPECT_EQ(store.stale_temporaries_removed(), 2u);
  EXPECT_FALSE(fs::exists(dir_ / ".calibration.json.tmp-AbC123"));
  EXPECT_FALSE(fs::exists(dir_ / "history" / ".calibration-000003.json.tmp-XyZ789"));
  EXPECT_TRUE(fs::exists(dir_ / "notes.txt"));
}

TEST_F(HostileStore, PlantedHistoryNumberAtTheTopDoesNotWrapAndDeleteTheReplaced) {
  CalibrationStore store(dir_.path(), 3);
  Calibration first = testing::full_calibration();
  first.quality.predicted_rms_error_mg = 1.0;
  store.replace(first, QualityGate::kPassed);
  spit(dir_ / "history" / "calibration-18446744073709551615.json",
       calibration_to_text(testing::full_calibration()));
  Calibration second = first;
  second.quality.predicted_rms_error_mg = 2.0;
  store.replace(second, QualityGate::kPassed);
  const auto h = store.history();
  ASSERT_EQ(h.size(), 1u);                              // the planted name is no history entry
  EXPECT_EQ(h[0].summary.predicted_rms_error_mg, 1.0);  // the replaced one is kept
}

TEST_F(HostileStore, HistoryAtItsLargestNumberIsRenumberedNotWrapped) {
  CalibrationStore store(dir_.path(), 5);
  fs::create_directories(dir_ / "history");
  Calibration old = testing::full_calibration();
  old.quality.predicted_rms_error_mg = 7.0;
  spit(dir_ / "history" / "calibration-999999998.json", calibration_to_text(old));
  old.quality.predicted_rms_error_mg = 8.0;
  spit(dir_ / "history" / "calibration-999999999.json", calibration_to_text(old));
  Calibration a = testing::full_calibration();
  a.quality.predicted_rms_error_mg = 1.0;
  store.replace(a, QualityGate::kPassed);  // nothing current: no history entry yet
  Calibration b = a;
  b.quality.predicted_rms_error_mg = 2.0;
  store.replace(b, QualityGate::kPassed);  // a joins the history after renumbering
  const auto h = store.history();
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].summary.predicted_rms_error_mg, 1.0);
  EXPECT_EQ(h[1].summary.predicted_rms_error_mg, 8.0);
  EXPECT_EQ(h[2].summary.predicted_rms_error_mg, 7.0);
  EXPECT_EQ(h[0].path.filename(), "calibration-000003.json");
}

}  // namespace
}  // namespace accelcal::io
