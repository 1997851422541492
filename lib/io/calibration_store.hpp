// Where the daemon keeps its calibration: a state directory holding `calibration.json` (the one
// in use) and `history/` with the last few it replaced, any of which can be restored. Every
// change is atomic (atomic_file.hpp); a corrupt current file is moved aside, never lost and
// never used.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/calibration_summary.hpp"
#include "accelcal/gyro_calibration.hpp"

namespace accelcal::io {

// The solver's quality-gate verdict, as the caller of replace() states it.
enum class QualityGate { kPassed, kRejected };

struct StoreLoadResult {
  std::optional<Calibration> calibration;  // nullopt: nothing stored, or the stored file was bad
  std::string error;                       // non-empty when the stored file was bad
  std::filesystem::path moved_aside_to;    // where the bad file now is
};

// What replace() did with the `gyro` object of the file it replaced.
struct ReplaceOutcome {
  bool gyro_kept = false;    // carried over into the new file unchanged
  std::string gyro_dropped;  // why it could not be carried over (unreadable); empty otherwise
};

struct HistoryEntry {
  std::size_t number = 0;  // 1 = the calibration replaced most recently, 2 = the one before...
  std::filesystem::path path;
  CalibrationSummary summary;  // from the file; default (unbounded, empty) when it does not load
  std::string error;           // non-empty when the file does not load
};

class CalibrationStore {
 public:
  static constexpr std::size_t kDefaultKeepPrevious = 5;
  static constexpr const char* kCurrentName = "calibration.json";

  // Creates `directory` (and history/) when missing and removes temporary files a crashed save
  // left there. Throws accelcal::SystemError.
  explicit CalibrationStore(std::filesystem::path directory,
                            std::size_t keep_previous = kDefaultKeepPrevious);

  const std::filesystem::path& directory() const { return directory_; }
  std::filesystem::path current_path() const { return directory_ / kCurrentName; }
  // How many stale temporary files the constructor removed.
  std::size_t stale_temporaries_removed() const { return stale_temporaries_removed_; }

  // The calibration in use. A file that cannot be parsed or validated, or is no regular file
  // (a directory, a symlink to a device, a FIFO: refused by type before reading) or is larger
  // than kMaxCalibrationFileBytes, is renamed to calibration.json.bad-<UTC time> and reported
  // in `error` (naming the field or line:column and the new name); one that cannot be read is
  // left in place and reported. The caller then runs uncalibrated. Throws only when a bad file
  // cannot be moved aside.
  StoreLoadResult load();

  // Makes `cal` the calibration in use; the one it replaces goes to the history (oldest
  // entries beyond keep_previous are deleted). Refuses (accelcal::Error) a calibration the
  // caller did not pass through the quality gate. Atomic: on failure the current file is
  // untouched.
  // The file's `gyro` object is the one thing an accelerometer session does not solve: this
  // form carries the replaced file's over unchanged (a session without the gyro must not erase
  // a gyro calibration the user stored), the other writes `gyro` (both solved together).
  ReplaceOutcome replace(const Calibration& cal, QualityGate gate);
  void replace(const Calibration& cal, const GyroCalibration& gyro, QualityGate gate);

  // Previous calibrations, most recent first.
  std::vector<HistoryEntry> history() const;

  // Makes history entry `number` (1-based, as history() numbers them) the calibration in use,
  // with its own `gyro` object or none, as it was stored; the current one goes to the history,
  // so a restore can itself be undone. Throws
  // accelcal::Error for a number that does not exist, io::FormatError for a bad entry.
  Calibration restore(std::size_t number);

 private:
  std::filesystem::path history_dir() const { return directory_ / "history"; }
  std::vector<std::filesystem::path> history_files() const;  // most recent first
  void prune_history() const;
  // The history link, the atomic write and the pruning of every replace.
  void install(const std::string& text);
  void renumber_history(const std::vector<std::filesystem::path>& files) const;

  std::filesystem::path directory_;
  std::size_t keep_previous_;
  std::size_t stale_temporaries_removed_ = 0;
};

}  // namespace accelcal::io
