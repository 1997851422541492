#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "io/utc_time.hpp"

namespace accelcal::io {

namespace {

std::filesystem::path directory_of(const std::filesystem::path& path) {
  const auto parent = path.parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

// Removes the temporary file unless the rename consumed it.
class TempFile {
 public:
  explicit TempFile(std::string path) : path_(std::move(path)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (!path_.empty())
      ::unlink(path_.c_str());
  }
  void release() { path_.clear(); }

 private:
  std::string path_;
};

void write_all(int fd, std::string_view content, const std::string& where) {
  while (!content.empty()) {
    const ssize_t n = ::write(fd, content.data(), content.size());
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0)
      throw SystemError(where, "cannot write", errno);
    content.remove_prefix(static_cast<std::size_t>(n));
  }
}

}  // namespace

void sync_directory(const std::filesystem::path& directory) {
  UniqueFd dir(::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (!dir)
    throw SystemError(directory.string(), "cannot open directory to sync it", errno);
  if (::fsync(dir.get()) != 0)
    throw SystemError(directory.string(), "cannot fsync directory", errno);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content,
                           mode_t mode) {
  const std::string target = path.string();
  const std::filesystem::path dir = directory_of(path);
  std::string temp = (dir / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  UniqueFd fd(::mkostemp(temp.data(), O_CLOEXEC));
  if (!fd)
    throw SystemError(temp, "cannot create a temporary file beside " + target, errno);
  TempFile guard(temp);
  if (::fchmod(fd.get(), mode) != 0)
    throw SystemError(temp, "cannot set permissions", errno);
  write_all(fd.get(), content, temp);
  if (::fsync(fd.get()) != 0)
    throw SystemError(temp, "cannot fsync", errno);
  if (fd.close() != 0)
    throw SystemError(temp, "cannot close", errno);
  if (::rename(temp.c_str(), target.c_str()) != 0)
    throw SystemError(target, "cannot rename " + temp + " over it", errno);
  guard.release();
  sync_directory(dir);
}

std::filesystem::path move_aside_as_bad(const std::filesystem::path& file, std::string_view what) {
  std::error_code ec;
  std::filesystem::path aside = file;
  aside += ".bad-" + utc_compact_timestamp();
  for (int n = 1; std::filesystem::exists(aside, ec); ++n) {
    aside = file;
    aside += ".bad-" + utc_compact_timestamp() + "-" + std::to_string(n);
  }
  if (std::rename(file.c_str(), aside.c_str()) != 0)
    throw SystemError(file.string(), "cannot move the corrupt " + std::string(what) + " aside",
                      errno);
  sync_directory(file.parent_path());
  return aside;
}

}  // namespace accelcal::io
