#include "topic_names.hpp"

#include <fmt/format.h>
#include <mosquitto.h>

namespace accelcal::mqtt {

namespace {
constexpr std::size_t kMaxPrefixBytes = 200;  // leaves room for /<board>/<leaf> under 65535
constexpr std::size_t kMaxBoardIdBytes = 64;
}  // namespace

std::optional<std::string> prefix_problem(std::string_view prefix) {
  if (prefix.empty())
    return "is empty";
  if (prefix.size() > kMaxPrefixBytes)
    return fmt::format("is {} bytes long (at most {})", prefix.size(), kMaxPrefixBytes);
  if (prefix.find('\0') != std::string_view::npos)
    return "contains a NUL character";
  const std::string text(prefix);
  if (mosquitto_validate_utf8(text.c_str(), static_cast<int>(text.size())) != MOSQ_ERR_SUCCESS)
    return "is not valid UTF-8";
  if (prefix.find_first_of("+#") != std::string_view::npos)
    return "contains a wildcard ('+' or '#'), which a published topic may not";
  if (prefix.front() == '/' || prefix.back() == '/')
    return "starts or ends with '/'";
  if (prefix.find("//") != std::string_view::npos)
    return "has an empty level ('//')";
  if (prefix.front() == '$')
    return "starts with '$' (reserved for the broker's own topics)";
  return std::nullopt;
}

std::optional<std::string> board_id_problem(std::string_view board_id) {
  if (board_id.empty() || board_id.size() > kMaxBoardIdBytes)
    return fmt::format("must be 1 to {} characters long", kMaxBoardIdBytes);
  for (const char c : board_id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok)
      return fmt::format("has '{}': only letters, digits, '_' and '-' are allowed", c);
  }
  return std::nullopt;
}

TopicNames::TopicNames(std::string prefix, std::string board_id)
    : board_id_(std::move(board_id)), base_(std::move(prefix) + "/" + board_id_) {}

}  // namespace accelcal::mqtt
