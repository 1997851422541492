#include "io/whole_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"

namespace accelcal::io {

std::string read_whole_file(const std::string& path) {
  const bool is_stdin = path == "-";
  const std::string name = is_stdin ? "<stdin>" : path;
  UniqueFd owned(is_stdin ? -1 : ::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (!is_stdin && !owned)
    throw SystemError(path, "cannot open", errno);
  const int fd = is_stdin ? STDIN_FILENO : owned.get();
  // Regular files: one read into a buffer of the right size; pipes: grow as data comes.
  std::string content;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode))
    content.resize(static_cast<std::size_t>(st.st_size) + 1);
  std::size_t used = 0;
  for (;;) {
    if (used == content.size())
      content.resize(std::max<std::size_t>(content.size() * 2, 1 << 16));
    const ssize_t got = ::read(fd, content.data() + used, content.size() - used);
    if (got < 0 && errno == EINTR)
      continue;
    if (got < 0)
      throw SystemError(name, "cannot read", errno);
    if (got == 0)
      break;
    used += static_cast<std::size_t>(got);
  }
  content.resize(used);
  return content;
}

bool MappedFile::can_map(const std::string& path) {
  struct stat st {};
  return path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0;
}

MappedFile::MappedFile(const std::string& path) {
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (!fd)
    throw SystemError(path, "cannot open", errno);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    throw SystemError(path, "cannot stat", errno);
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
