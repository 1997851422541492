// Reading a whole file at once (one read into a buffer of the file's size): the fast path for
// the sample reader and the calibration loader.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace accelcal::io {

// The content of `path`, or of standard input for "-". Throws accelcal::SystemError naming the
// path ("<stdin>" for "-").
std::string read_whole_file(const std::string& path);

}  // namespace accelcal::io

namespace accelcal::io {

// A regular file mapped read-only with every page populated in one call (one system call
// instead of one page fault per 4 KiB, which costs ~10 us each in a VM). Move-only.
class MappedFile {
 public:
  // Throws accelcal::SystemError naming the path.
  explicit MappedFile(const std::string& path);
  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  std::string_view text() const { return {static_cast<const char*>(data_), size_}; }
  // False for pipes, terminals and other files mmap cannot map: use read_whole_file.
  static bool can_map(const std::string& path);

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace accelcal::io
