// Malformed input (a sample file, a calibration file): an accelcal::Error that also keeps the
// place as numbers, so callers can tell "bad input" (exit 2) from an I/O failure and tests can
// check the line and column a message points at.
#pragma once

#include <cstddef>
#include <string>

#include "accelcal/error.hpp"

namespace accelcal::io {

class FormatError : public Error {
 public:
  // "file:line:column: what" (line and column 1-based; column 0 leaves it out).
  FormatError(std::string file, std::size_t line, std::size_t column, const std::string& what);
  // "file: field 'matrix'[1][2]: what" for a JSON field, or "file: what" for an empty `field`.
  FormatError(std::string file, const std::string& field, const std::string& what);

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }      // 0 when not a text position
  std::size_t column() const noexcept { return column_; }  // 0 when unknown
  const std::string& field() const noexcept { return field_; }

 private:
  std::string file_;
  std::size_t line_ = 0;
  std::size_t column_ = 0;
  std::string field_;
};

}  // namespace accelcal::io
