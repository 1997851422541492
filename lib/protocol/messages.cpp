#include "protocol/messages.hpp"

#include <type_traits>

namespace accelcal::protocol {

const char* class_name(const Message& message) {
  return std::visit(
      [](const auto& m) -> const char* {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Version>)
          return "VERSION";
        else if constexpr (std::is_same_v<T, Sample>)
          return "SAMPLE";
        else if constexpr (std::is_same_v<T, Status>)
          return "STATUS";
        else if constexpr (std::is_same_v<T, CalProgress>)
          return "CAL_PROGRESS";
        else if constexpr (std::is_same_v<T, CalResult>)
          return "CAL_RESULT";
        else if constexpr (std::is_same_v<T, CalibrationInfo>)
          return "CALIBRATION";
        else if constexpr (std::is_same_v<T, Watch>)
          return "WATCH";
        else if constexpr (std::is_same_v<T, Overflow>)
          return "OVERFLOW";
        else if constexpr (std::is_same_v<T, SampleRing>)
          return "SAMPLE_RING";
        else if constexpr (std::is_same_v<T, Health>)
          return "HEALTH";
        else if constexpr (std::is_same_v<T, Level>)
          return "LEVEL";
        else if constexpr (std::is_same_v<T, History>)
          return "HISTORY";
        else
          return "ERROR";
      },
      message);
}

}  // namespace accelcal::protocol
