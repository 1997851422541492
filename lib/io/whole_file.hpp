// Reading a whole file at once (one read into a buffer of the file's size): the fast path for
// the sample reader and the calibration loader. Every read is bounded: the caller names the
// largest size it accepts (io/input_limits.hpp), and a path that is not a regular file is
// refused by its type before anything is read (a FIFO is opened without blocking).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace accelcal::io {

// The content of `path`, or of standard input for "-" (which may be a pipe). Throws
// io::FormatError naming the path ("<stdin>" for "-") for a special file or a content larger
// than `max_bytes` (the message gives the limit), accelcal::SystemError when it cannot be
// opened or read.
std::string read_whole_file(const std::string& path, std::size_t max_bytes);

// Throws io::FormatError unless `path` names a regular file of at most `max_bytes` (following
// symlinks): "is a directory", "is a character device", ... or the limit.
void check_regular_file(const std::string& path, std::size_t max_bytes);

}  // namespace accelcal::io

namespace accelcal::io {

// A regular file mapped read-only with every page populated in one call (one system call
// instead of one page fault per 4 KiB, which costs ~10 us each in a VM). Move-only.
class MappedFile {
 public:
  // Throws io::FormatError for a special file or one larger than `max_bytes`,
  // accelcal::SystemError naming the path when it cannot be opened or mapped.
  MappedFile(const std::string& path, std::size_t max_bytes);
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
