// Reading a whole file at once (one read into a buffer of the file's size): the fast path for
// the sample reader and the calibration loader.
#pragma once

#include <string>

namespace accelcal::io {

// The content of `path`, or of standard input for "-". Throws accelcal::SystemError naming the
// path ("<stdin>" for "-").
std::string read_whole_file(const std::string& path);

}  // namespace accelcal::io
