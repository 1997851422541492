// Where the daemon keeps the holds of its calibration sessions (`holds.json` in the state
// directory, beside calibration.json), so a later session, e.g. at another temperature, solves
// from its own holds plus the kept ones (docs/calibration-format.md, "The kept holds").
// Versioned JSON, bounded to kMaxKeptHolds (the oldest go first), every save atomic
// (atomic_file.hpp); a corrupt file is moved aside to holds.json.bad-<UTC time> and reported,
// as the calibration store does, and the daemon runs on with no kept holds.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "accelcal/orientation.hpp"

namespace accelcal::io {

// One accepted hold: its mean reading (nominal g), per-sample variance, sample count and mean
// die temperature in `hold`, and when it was held.
struct KeptHold {
  Orientation hold;
  std::string time_utc;  // "2026-12-21T16:30:00Z"
};

struct HoldLoadResult {
  std::vector<KeptHold> holds;  // oldest first; empty when none kept or the file was bad
  std::string error;            // non-empty when the file was bad (names the field)
  std::filesystem::path moved_aside_to;
};

// The file's text <-> holds. Parsing throws io::FormatError naming `source` and the field
// ('holds'[3].'temp_c': a temperature missing, null, out of [-40, 85] C, ...).
std::string holds_to_text(const std::vector<KeptHold>& holds);
std::vector<KeptHold> holds_from_text(std::string_view text, const std::string& source);

class HoldStore {
 public:
  static constexpr const char* kFileName = "holds.json";
  static constexpr int kFormatVersion = 1;
  // About 8 sessions of 24 orientations; ~40 KiB. Beyond it the oldest holds are dropped.
  static constexpr std::size_t kMaxKeptHolds = 192;

  // `directory` must exist (the calibration store creates it).
  explicit HoldStore(std::filesystem::path directory);

  std::filesystem::path path() const { return directory_ / kFileName; }

  // The kept holds. A file that does not parse or validate (or is no regular file, or is larger
  // than kMaxHoldFileBytes) is moved aside and reported in `error`; one that cannot be read is
  // left in place and reported. Throws only when a bad file cannot be moved aside.
  HoldLoadResult load() const;

  // Replaces the kept holds with `holds` (oldest first), keeping only the newest kMaxKeptHolds.
  // Atomic; throws accelcal::SystemError (the old file is then untouched) or accelcal::Error for
  // a hold that cannot be written (non-finite value, no temperature).
  void save(std::vector<KeptHold> holds) const;

 private:
  std::filesystem::path directory_;
};

}  // namespace accelcal::io
