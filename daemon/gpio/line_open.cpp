#include "daemon/gpio/line_open.hpp"

#include <dirent.h>
#include <sys/stat.h>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <memory>
#include <string_view>

#include "accelcal/device_access.hpp"
#include "accelcal/error.hpp"

namespace accelcal::gpio {
namespace {

bool all_digits(std::string_view s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string chips_summary() {
  const auto chips = list_chips();
  if (chips.empty())
    return "no GPIO chips exist under /dev (is the GPIO driver loaded?)";
  std::string s = "chips that exist:";
  for (const auto& c : chips)
    s += fmt::format(" {} [{}] ({} lines);", c.path, c.label, c.num_lines);
  s.pop_back();
  return s;
}

std::string lines_summary(const Chip& chip) {
  const ChipInfo info = chip.info();
  std::string named;
  for (unsigned i = 0; i < info.num_lines; ++i) {
    const LineInfo l = chip.line_info(i);
    if (!l.name.empty())
      named += fmt::format(" {}={}", i, l.name);
  }
  return fmt::format("{} has lines 0..{}{}{}", info.path, info.num_lines - 1,
                     named.empty() ? " (none named)" : "; named:", named);
}

Chip open_chip(const std::string& path, const std::string& where) {
  try {
    return Chip(path);
  } catch (const SystemError& e) {
    if (e.errnum() == EACCES || e.errnum() == EPERM)
      throw SystemError(where, explain_device_refusal(e.errnum(), path, "char-gpiochip"),
                        e.errnum());
    throw SystemError(where, fmt::format("cannot open {}; {}", path, chips_summary()), e.errnum());
  }
}

unsigned resolve_line(const Chip& chip, const LineAddress& address) {
  const ChipInfo info = chip.info();
  if (all_digits(address.line)) {
    const unsigned long offset = std::stoul(address.line);
    if (offset >= info.num_lines)
      throw Error(address.where,
                  fmt::format("line {} does not exist: {}", address.line, lines_summary(chip)));
    return static_cast<unsigned>(offset);
  }
  if (const auto offset = chip.find_line(address.line))
    return *offset;
  throw Error(address.where, fmt::format("no line named '{}' on {}: {}", address.line, info.path,
                                         lines_summary(chip)));
}

// Maps a failed request to the message the operator needs.
[[noreturn]] void explain_request_failure(const SystemError& e, const Chip& chip, unsigned offset,
                                          const LineAddress& address) {
  const ChipInfo info = chip.info();
  if (e.errnum() == EBUSY) {
    const LineInfo l = chip.line_info(offset);
    throw SystemError(
        address.where,
        fmt::format("{} line {} is busy: held by '{}' (see gpioinfo {})", info.path, offset,
                    l.consumer.empty() ? "an unnamed consumer" : l.consumer, info.name),
        e.errnum());
  }
  if (e.errnum() == EACCES || e.errnum() == EPERM) {
    throw SystemError(address.where,
                      fmt::format("requesting {} line {}: {}", info.path, offset,
                                  explain_device_refusal(e.errnum(), info.path, "char-gpiochip")),
                      e.errnum());
  }
  throw SystemError(address.where, e.what(), e.errnum());
}

std::string describe(const ChipInfo& info, unsigned offset) {
  return fmt::format("{} ({}) line {}", info.path, info.label, offset);
}

}  // namespace

std::vector<ChipInfo> list_chips() {
  std::vector<ChipInfo> chips;
  std::unique_ptr<DIR, int (*)(DIR*)> dir(::opendir("/dev"), ::closedir);
  if (!dir)
    return chips;
  while (const dirent* entry = ::readdir(dir.get())) {
    const std::string name = entry->d_name;
    if (name.rfind("gpiochip", 0) != 0)
      continue;
    const std::string path = "/dev/" + name;
    if (!is_gpiochip_device(path))
      continue;
    try {
      chips.push_back(Chip(path).info());
    } catch (const Error&) {
      chips.push_back({path, name, "cannot open", 0});
    }
  }
  std::sort(chips.begin(), chips.end(),
            [](const ChipInfo& a, const ChipInfo& b) { return a.name < b.name; });
  return chips;
}

std::string resolve_chip_path(const std::string& chip, const std::string& where) {
  if (!chip.empty() && chip.front() == '/')
    return chip;
  if (all_digits(chip))
    return "/dev/gpiochip" + chip;
  const std::string dev = "/dev/" + chip;
  struct stat st {};
  if (::stat(dev.c_str(), &st) == 0)
    return dev;
  for (const auto& c : list_chips())
    if (c.label == chip)
      return c.path;
  throw Error(where, fmt::format("no GPIO chip '{}': {}", chip, chips_summary()));
}

OpenedInput open_input(const LineAddress& address, const InputSettings& settings) {
  const std::string path = resolve_chip_path(address.chip, address.where);
  Chip chip = open_chip(path, address.where);
  const unsigned offset = resolve_line(chip, address);
  try {
    InputRequest request = chip.request_input(offset, settings);
    return {std::move(request), describe(chip.info(), offset)};
  } catch (const SystemError& e) {
    explain_request_failure(e, chip, offset, address);
  }
}

OpenedOutput open_output(const LineAddress& address, bool active_low, bool initial_active,
                         const std::string& consumer) {
  const std::string path = resolve_chip_path(address.chip, address.where);
  Chip chip = open_chip(path, address.where);
  const unsigned offset = resolve_line(chip, address);
  try {
    OutputRequest request = chip.request_output(offset, active_low, initial_active, consumer);
    return {std::move(request), describe(chip.info(), offset)};
  } catch (const SystemError& e) {
    explain_request_failure(e, chip, offset, address);
  }
}

}  // namespace accelcal::gpio
