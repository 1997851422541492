#include "io/format_error.hpp"

#include <utility>

namespace accelcal::io {

namespace {
std::string text_place(const std::string& file, std::size_t line, std::size_t column) {
  std::string where = file;
  if (line != 0)
    where += ":" + std::to_string(line);
  if (line != 0 && column != 0)
    where += ":" + std::to_string(column);
  return where;
}
std::string field_place(const std::string& file, const std::string& field) {
  return field.empty() ? file : file + ": field " + field;
}
}  // namespace

FormatError::FormatError(std::string file, std::size_t line, std::size_t column,
                         const std::string& what)
    : Error(text_place(file, line, column), what),
      file_(std::move(file)),
      line_(line),
      column_(column) {}

FormatError::FormatError(std::string file, const std::string& field, const std::string& what)
    : Error(field_place(file, field), what), file_(std::move(file)), field_(field) {}

}  // namespace accelcal::io
