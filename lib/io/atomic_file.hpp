// Replacing a file so that a reader (or a crash, or a power cut) sees either the old content
// or the new one, never a mix: write a temporary file in the same directory, fsync it, rename
// it over the target, fsync the directory.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string_view>

namespace accelcal::io {

// Throws accelcal::SystemError naming the path and the step that failed; on any failure the
// temporary file is removed and the old file (if any) is untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view content,
                           mode_t mode = 0644);

// fsync()s a directory, so a rename or link inside it survives a crash.
void sync_directory(const std::filesystem::path& directory);

// Renames a corrupt `file` to `<file>.bad-<UTC time>` (`-N` added if that exists) in its own
// directory and fsyncs the directory: kept for a post-mortem, out of the way of the next load.
// Returns the new path; throws accelcal::SystemError ("cannot move the corrupt <what> aside").
std::filesystem::path move_aside_as_bad(const std::filesystem::path& file, std::string_view what);

}  // namespace accelcal::io
