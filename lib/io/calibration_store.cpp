#include "io/calibration_store.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <limits>
#include <system_error>

#include "accelcal/error.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_file.hpp"
#include "io/calibration_json.hpp"
#include "io/format_error.hpp"
#include "io/gyro_calibration_json.hpp"
#include "io/input_limits.hpp"
#include "io/utc_time.hpp"
#include "io/whole_file.hpp"

namespace accelcal::io {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kHistoryPrefix = "calibration-";
constexpr std::string_view kHistorySuffix = ".json";
// History numbers stay below this (a save a second for 31 years); a larger number in a name
// (a planted calibration-18446744073709551615.json) is no history entry, and reaching it
// renumbers the entries from 1 instead of wrapping to 0 (which sorted the newest entry last
// and pruned it).
constexpr unsigned long kMaxHistorySequence = 999'999'999;

// The sequence number in "calibration-000012.json", or nullopt for any other name.
std::optional<unsigned long> history_sequence(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.size() <= kHistoryPrefix.size() + kHistorySuffix.size() ||
      name.compare(0, kHistoryPrefix.size(), kHistoryPrefix) != 0 ||
      name.compare(name.size() - kHistorySuffix.size(), kHistorySuffix.size(), kHistorySuffix) !=
          0) {
    return std::nullopt;
  }
  const char* first = name.data() + kHistoryPrefix.size();
  const char* last = name.data() + name.size() - kHistorySuffix.size();
  unsigned long seq = 0;
  const auto [ptr, ec] = std::from_chars(first, last, seq);
  if (ec != std::errc() || ptr != last || seq > kMaxHistorySequence)
    return std::nullopt;
  return seq;
}

std::string history_name(unsigned long seq) {
  std::string digits = std::to_string(seq);
  if (digits.size() < 6)
    digits.insert(0, 6 - digits.size(), '0');
  return std::string(kHistoryPrefix) + digits + std::string(kHistorySuffix);
}

void make_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw SystemError(dir.string(), "cannot create the state directory", ec.value());
}

// Removes ".<name>.tmp-XXXXXX" files write_file_atomically left behind when the process died
// between creating and renaming them. Only the daemon writes the store, and it writes nothing
// while a store is being opened, so every such file is stale.
std::size_t remove_stale_temporaries(const fs::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos &&
        entry.is_regular_file(ec)) {
      if (fs::remove(entry.path(), ec))
        ++removed;
    }
  }
  return removed;
}

}  // namespace

CalibrationStore::CalibrationStore(fs::path directory, std::size_t keep_previous)
    : directory_(std::move(directory)), keep_previous_(keep_previous) {
  make_directory(directory_);
  make_directory(history_dir());
  stale_temporaries_removed_ =
      remove_stale_temporaries(directory_) + remove_stale_temporaries(history_dir());
}

StoreLoadResult CalibrationStore::load() {
  StoreLoadResult result;
  const fs::path current = current_path();
  std::error_code ec;
  // lstat: a dangling symlink or a symlink loop is something stored that cannot be read, not
  // "nothing stored".
  if (fs::symlink_status(current, ec).type() == fs::file_type::not_found)
    return result;
  try {
    result.calibration = load_calibration(current);
    return result;
  } catch (const SystemError& e) {
    // Unreadable (permissions, I/O error): left where it is; the daemon runs uncalibrated and
    // says why, rather than not starting.
    result.error = std::string(e.what()) + " (left in place)";
    return result;
  } catch (const FormatError& e) {
    // Also a directory, a device, a FIFO or a file beyond the size limit (refused by type and
    // size before reading).
    // Keep the bad file for a post-mortem, out of the way of the next load.
    const fs::path aside = move_aside_as_bad(current, "calibration");
    result.error = std::string(e.what()) + " (moved aside to " + aside.string() + ")";
    result.moved_aside_to = aside;
    return result;
  }
}

namespace {

void require_gate(QualityGate gate, const fs::path& current) {
  if (gate != QualityGate::kPassed) {
    throw Error(current.string(),
                "refusing to store a calibration that did not pass the quality gate");
  }
}

}  // namespace

ReplaceOutcome CalibrationStore::replace(const Calibration& cal, QualityGate gate) {
  require_gate(gate, current_path());
  nlohmann::ordered_json doc = calibration_to_json(cal);  // may throw before anything changes
  ReplaceOutcome outcome;
  std::error_code ec;
  if (fs::is_regular_file(current_path(), ec)) {
    try {
      if (auto gyro = load_gyro_object(current_path())) {
        doc["gyro"] = std::move(*gyro);
        outcome.gyro_kept = true;
      }
    } catch (const Error& e) {
      // The replaced file stays in the history, its gyro object with it.
      outcome.gyro_dropped = e.what();
    }
  }
  install(json_to_text(doc));
  return outcome;
}

void CalibrationStore::replace(const Calibration& cal, const GyroCalibration& gyro,
                               QualityGate gate) {
  require_gate(gate, current_path());
  nlohmann::ordered_json doc = calibration_to_json(cal);
  doc["gyro"] = gyro_calibration_to_json(gyro);
  install(json_to_text(doc));
}

void CalibrationStore::install(const std::string& text) {
  const fs::path current = current_path();
  std::error_code ec;
  if (fs::exists(current, ec)) {
    // The old file joins the history by a hard link: no copy, and the rename below then only
    // swaps which inode calibration.json names.
    auto files = history_files();
    if (!files.empty() && *history_sequence(files.front()) >= kMaxHistorySequence) {
      renumber_history(files);
      files = history_files();
    }
    const unsigned long next = files.empty() ? 1 : *history_sequence(files.front()) + 1;
    const fs::path entry = history_dir() / history_name(next);
    if (::link(current.c_str(), entry.c_str()) != 0) {
      // Filesystems without hard links: copy instead (still atomic per file).
      write_file_atomically(entry, read_whole_file(current.string(), kMaxCalibrationFileBytes));
    }
    sync_directory(history_dir());
  }
  write_file_atomically(current, text);
  prune_history();
}

std::vector<fs::path> CalibrationStore::history_files() const {
  std::vector<std::pair<unsigned long, fs::path>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(history_dir(), ec)) {
    if (auto seq = history_sequence(entry.path()))
      found.emplace_back(*seq, entry.path());
  }
  if (ec)
    throw SystemError(history_dir().string(), "cannot list the history", ec.value());
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<fs::path> paths;
  for (auto& [seq, path] : found)
    paths.push_back(std::move(path));
  return paths;
}

void CalibrationStore::renumber_history(const std::vector<fs::path>& files) const {
  // Oldest first to 1, 2, ...: every new number is below every old one, so no rename replaces
  // an entry not yet renumbered.
  unsigned long seq = 0;
  for (auto it = files.rbegin(); it != files.rend(); ++it) {
    const fs::path to = history_dir() / history_name(++seq);
    if (to != *it && ::rename(it->c_str(), to.c_str()) != 0)
      throw SystemError(it->string(), "cannot renumber a history entry", errno);
  }
  sync_directory(history_dir());
}

void CalibrationStore::prune_history() const {
  const auto files = history_files();
  for (std::size_t i = keep_previous_; i < files.size(); ++i) {
    std::error_code ec;
    fs::remove(files[i], ec);
    if (ec)
      throw SystemError(files[i].string(), "cannot remove an old history entry", ec.value());
  }
}

std::vector<HistoryEntry> CalibrationStore::history() const {
  std::vector<HistoryEntry> entries;
  std::size_t number = 0;
  for (const auto& path : history_files()) {
    HistoryEntry e;
    e.number = ++number;
    e.path = path;
    try {
      e.summary = summarize(load_calibration(path));
    } catch (const Error& err) {
      e.error = err.what();
    }
    entries.push_back(std::move(e));
  }
  return entries;
}

Calibration CalibrationStore::restore(std::size_t number) {
  const auto files = history_files();
  if (number == 0 || number > files.size()) {
    throw Error(history_dir().string(), "no history entry " + std::to_string(number) +
                                            " (there are " + std::to_string(files.size()) + ")");
  }
  const fs::path& entry = files[number - 1];
  // Validated whole (the calibration and its gyro object, if any), then installed byte for
  // byte: it passed the gate when it was first stored, and comes back as it was.
  Calibration cal = load_calibration(entry);
  load_gyro_calibration(entry);
  install(read_whole_file(entry.string(), kMaxCalibrationFileBytes));
  return cal;
}

}  // namespace accelcal::io
