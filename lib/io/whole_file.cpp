#include "io/whole_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "io/format_error.hpp"

namespace accelcal::io {

namespace {

const char* type_name(mode_t mode) {
  if (S_ISDIR(mode))
    return "a directory";
  if (S_ISCHR(mode))
    return "a character device";
  if (S_ISBLK(mode))
    return "a block device";
  if (S_ISFIFO(mode))
    return "a FIFO";
  if (S_ISSOCK(mode))
    return "a socket";
  return "not a regular file";
}

[[noreturn]] void refuse_type(const std::string& name, mode_t mode) {
  throw FormatError(name, "", fmt::format("is {}, not a regular file", type_name(mode)));
}

[[noreturn]] void refuse_size(const std::string& name, std::size_t max_bytes) {
  throw FormatError(name, "",
                    fmt::format("larger than the limit of {} bytes for this input", max_bytes));
}

// Opens `path` for reading without blocking on a FIFO and refuses anything but a regular file
// of at most `max_bytes`.
UniqueFd open_regular(const std::string& path, std::size_t max_bytes, struct stat& st) {
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY));
  if (!fd)
    throw SystemError(path, "cannot open", errno);
  if (::fstat(fd.get(), &st) != 0)
    throw SystemError(path, "cannot stat", errno);
  if (!S_ISREG(st.st_mode))
    refuse_type(path, st.st_mode);
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    refuse_size(path, max_bytes);
  return fd;
}

}  // namespace

void check_regular_file(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  (void)open_regular(path, max_bytes, st);
}

std::string read_whole_file(const std::string& path, std::size_t max_bytes) {
  const bool is_stdin = path == "-";
  const std::string name = is_stdin ? "<stdin>" : path;
  struct stat st {};
  UniqueFd owned;
  if (!is_stdin) {
    owned = open_regular(path, max_bytes, st);
    // Regular file opened with O_NONBLOCK: harmless, but reads below expect blocking.
    (void)::fcntl(owned.get(), F_SETFL, 0);
  } else if (::fstat(STDIN_FILENO, &st) == 0) {
    // Standard input may be a pipe or a terminal, but not a directory; a regular file is
    // measured before it is read.
    if (S_ISDIR(st.st_mode))
      refuse_type(name, st.st_mode);
    if (S_ISREG(st.st_mode) && static_cast<std::uintmax_t>(st.st_size) > max_bytes)
      refuse_size(name, max_bytes);
  }
  const int fd = is_stdin ? STDIN_FILENO : owned.get();
  // Regular files: one read into a buffer of the right size; pipes: grow as data comes, up to
  // one byte past the limit (a file that grows while read is caught the same way).
  std::string content;
  if (S_ISREG(st.st_mode))
    content.resize(std::min<std::size_t>(static_cast<std::size_t>(st.st_size), max_bytes) + 1);
  std::size_t used = 0;
  for (;;) {
    if (used == content.size()) {
      if (used > max_bytes)
        refuse_size(name, max_bytes);
      content.resize(std::min(std::max<std::size_t>(content.size() * 2, 1 << 16), max_bytes + 1));
    }
    const ssize_t got = ::read(fd, content.data() + used, content.size() - used);
    if (got < 0 && errno == EINTR)
      continue;
    if (got < 0)
      throw SystemError(name, "cannot read", errno);
    if (got == 0)
      break;
    used += static_cast<std::size_t>(got);
  }
  if (used > max_bytes)
    refuse_size(name, max_bytes);
  content.resize(used);
  return content;
}

bool MappedFile::can_map(const std::string& path) {
  struct stat st {};
  return path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0;
}

MappedFile::MappedFile(const std::string& path, std::size_t max_bytes) {
  struct stat st {};
  const UniqueFd fd = open_regular(path, max_bytes, st);
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ == 0)
    return;
  data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd.get(), 0);
  if (data_ == MAP_FAILED) {
    data_ = nullptr;
    throw SystemError(path, "cannot map", errno);
  }
}

MappedFile::MappedFile(MappedFile&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}

MappedFile& MappedFile::operator=(MappedFile&& other) noexcept {
  if (this != &other) {
    if (data_ != nullptr)
      ::munmap(data_, size_);
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
  }
  return *this;
}

MappedFile::~MappedFile() {
  if (data_ != nullptr)
    ::munmap(data_, size_);
}

}  // namespace accelcal::io
