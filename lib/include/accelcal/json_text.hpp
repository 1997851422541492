// Parsing a JSON text that came from outside (a socket line, a calibration file): the one place
// that turns every nlohmann failure into accelcal's own error. nlohmann reports a syntax error
// as parse_error but a number no double can hold (1e400) as out_of_range; a caller that caught
// only the first let the second escape and stop the daemon. Nothing but JsonTextError leaves.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <string_view>

#include "accelcal/error.hpp"

namespace accelcal {

class JsonTextError : public Error {
 public:
  JsonTextError(std::size_t offset, std::string reason);
  // 0-based byte offset of the character where parsing stopped (<= the text's size).
  std::size_t offset() const noexcept { return offset_; }
  // What is wrong, without nlohmann's position prefix ("syntax error while parsing value -
  // invalid literal; last read: 'tru'", "number overflow parsing '1e400'").
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::size_t offset_;
  std::string reason_;
};

// The document `text` holds. Throws JsonTextError for a syntax error, a number out of the range
// of a double, or trailing content; never any other exception type (std::bad_alloc aside).
nlohmann::json parse_json_text(std::string_view text);

}  // namespace accelcal
