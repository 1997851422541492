#include "accelcal/json_text.hpp"

#include <algorithm>
#include <utility>

namespace accelcal {

namespace {

using nlohmann::json;

// Walks a text that failed to parse to learn where and why: nlohmann hands the position and
// the exception to the SAX handler's parse_error for every kind of failure (syntax, number
// overflow), while the DOM parser without exceptions only says "discarded".
struct FailureLocator {
  std::size_t position = 0;
  std::string what;

  bool null() { return true; }
  bool boolean(bool) { return true; }
  bool number_integer(json::number_integer_t) { return true; }
  bool number_unsigned(json::number_unsigned_t) { return true; }
  bool number_float(json::number_float_t, const json::string_t&) { return true; }
  bool string(json::string_t&) { return true; }
  bool binary(json::binary_t&) { return true; }
  bool start_object(std::size_t) { return true; }
  bool key(json::string_t&) { return true; }
  bool end_object() { return true; }
  bool start_array(std::size_t) { return true; }
  bool end_array() { return true; }
  bool parse_error(std::size_t pos, const std::string&, const nlohmann::detail::exception& e) {
    position = pos;
    what = e.what();
    return false;
  }
};

// "[json.exception.parse_error.101] parse error at line 2, column 5: syntax error ..." -> the
// part after the position, since callers print the position themselves.
std::string without_position(const std::string& what) {
  const auto at = what.find("column ");
  if (at != std::string::npos) {
    const auto colon = what.find(": ", at);
    if (colon != std::string::npos)
      return what.substr(colon + 2);
  }
  const auto bracket = what.find("] ");
  return bracket != std::string::npos ? what.substr(bracket + 2) : what;
}

std::string describe(std::size_t offset, const std::string& reason) {
  return "byte " + std::to_string(offset + 1) + ": " + reason;
}

}  // namespace

JsonTextError::JsonTextError(std::size_t offset, std::string reason)
    : Error(describe(offset, reason)), offset_(offset), reason_(std::move(reason)) {}

json parse_json_text(std::string_view text) {
  json document = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (!document.is_discarded())
    return document;
  FailureLocator locator;
  json::sax_parse(text.begin(), text.end(), &locator, json::input_format_t::json,
                  /*strict=*/true);
  // The position is the count of characters read, so the failing one is the last of them.
  const std::size_t offset = std::min(locator.position > 0 ? locator.position - 1 : 0, text.size());
  throw JsonTextError(
      offset, locator.what.empty() ? std::string("invalid JSON") : without_position(locator.what));
}

}  // namespace accelcal
