// A fresh directory per test, removed with everything in it when the test is done.
#pragma once

#include <stdlib.h>

#include <cerrno>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace accelcal::test {

class TempDir {
 public:
  // Readable and traversable by other users too (for a test that drops privileges).
  static constexpr std::filesystem::perms kTraversable = std::filesystem::perms(0755);

  // Creates <temp dir>/<prefix>-XXXXXX (mkdtemp: mode 0700 unless `perms` says otherwise).
  explicit TempDir(std::string_view prefix = "accelcal-test",
                   std::optional<std::filesystem::perms> perms = std::nullopt) {
    std::string pattern =
        (std::filesystem::temp_directory_path() / (std::string(prefix) + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr)
      throw std::system_error(errno, std::generic_category(), "mkdtemp " + pattern);
    path_ = pattern;
    if (perms)
      std::filesystem::permissions(path_, *perms);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;  // best effort: a test's leftovers must not throw from here
    std::filesystem::remove_all(path_, ec);
  }

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace accelcal::test
