// JSON codec of the socket's objects: one object per line, each with a "class".
#pragma once

#include <string>
#include <string_view>

#include "protocol/messages.hpp"

namespace accelcal::protocol {

// The message as one JSON line, ending in '\n'.
std::string encode(const Message& message);

// SAMPLE is encoded for every sample: this appends to `out` without building a JSON tree.
// `with_raw` false leaves "raw" out even when the sample has it (clients that did not ask);
// `with_tilt` the same for roll_deg / pitch_deg.
void append_sample(const Sample& sample, std::string& out, bool with_raw = true,
                   bool with_tilt = true);

// Parses one line (with or without its '\n'). Throws accelcal::Error naming the field or the
// column for malformed JSON, an unknown class or a missing or mistyped field.
Message decode(std::string_view line);

}  // namespace accelcal::protocol
