// The libgpiod 1.6 adapter. In this generation a line belongs to its chip, so every request
// keeps the chip open through a shared handle; there is no kernel debounce (uAPI v1).
#include <gpiod.h>
#include <sys/stat.h>

#include <array>
#include <cerrno>
#include <string_view>

#include "daemon/gpio/backend_common.hpp"
#include "daemon/gpio/chip_backend.hpp"

namespace accelcal::gpio {
namespace {

using ChipHandle = std::shared_ptr<gpiod_chip>;

int request_flags(Bias bias, bool active_low) {
  int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  switch (bias) {
    case Bias::as_is:
      break;
    case Bias::disabled:
      flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE;
      break;
    case Bias::pull_up:
      flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
      break;
    case Bias::pull_down:
      flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN;
      break;
  }
  return flags;
}

int request_type(Edge edge) {
  switch (edge) {
    case Edge::rising:
      return GPIOD_LINE_REQUEST_EVENT_RISING_EDGE;
    case Edge::falling:
      return GPIOD_LINE_REQUEST_EVENT_FALLING_EDGE;
    case Edge::both:
      return GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
  }
  return GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
}

}  // namespace

struct Chip::Impl {
  ChipHandle chip;
  std::string path;

  gpiod_line* line(unsigned offset) const {
    gpiod_line* l = gpiod_chip_get_line(chip.get(), offset);
    if (l == nullptr)
      throw SystemError(detail::line_where(path, offset),
                        "no such line (the chip has " +
                            std::to_string(gpiod_chip_num_lines(chip.get())) + " lines)",
                        errno);
    return l;
  }
};

struct InputRequest::Impl {
  ChipHandle chip;  // keeps the line alive
  gpiod_line* line = nullptr;
  ~Impl() {
    if (line != nullptr)
      gpiod_line_release(line);
  }
};

struct OutputRequest::Impl {
  ChipHandle chip;
  gpiod_line* line = nullptr;
  ~Impl() {
    if (line != nullptr)
      gpiod_line_release(line);
  }
};

Chip::Chip(const std::string& path) : impl_(std::make_unique<Impl>()) {
  gpiod_chip* raw = gpiod_chip_open(path.c_str());
  if (raw == nullptr)
    throw SystemError(path, "cannot open the GPIO chip", errno);
  impl_->chip = ChipHandle(raw, gpiod_chip_close);
  impl_->path = path;
}
Chip::Chip(Chip&&) noexcept = default;
Chip& Chip::operator=(Chip&&) noexcept = default;
Chip::~Chip() = default;

ChipInfo Chip::info() const {
  gpiod_chip* c = impl_->chip.get();
  return {impl_->path, gpiod_chip_name(c), gpiod_chip_label(c), gpiod_chip_num_lines(c)};
}

LineInfo Chip::line_info(unsigned offset) const {
  gpiod_line* l = impl_->line(offset);
  if (gpiod_line_update(l) < 0)
    throw SystemError(detail::line_where(impl_->path, offset), "cannot read the line info", errno);
  const char* name = gpiod_line_name(l);
  const char* consumer = gpiod_line_consumer(l);
  return {offset, name ? name : "", gpiod_line_is_used(l), consumer ? consumer : ""};
}

std::optional<unsigned> Chip::find_line(std::string_view name) const {
  const unsigned n = gpiod_chip_num_lines(impl_->chip.get());
  for (unsigned i = 0; i < n; ++i) {
    gpiod_line* l = gpiod_chip_get_line(impl_->chip.get(), i);
    const char* line_name = l ? gpiod_line_name(l) : nullptr;
    if (line_name != nullptr && name == line_name)
      return i;
  }
  return std::nullopt;
}

InputRequest Chip::request_input(unsigned offset, const InputSettings& settings) {
  gpiod_line* l = impl_->line(offset);
  const gpiod_line_request_config config{settings.consumer.c_str(), request_type(settings.edge),
                                         request_flags(settings.bias, settings.active_low)};
  const std::string where = detail::line_where(impl_->path, offset);
  if (gpiod_line_request(l, &config, 0) < 0)
    throw SystemError(where, "cannot request the line for edge events", errno);
  auto impl = std::make_unique<InputRequest::Impl>();
  impl->chip = impl_->chip;
  impl->line = l;
  detail::set_nonblocking(gpiod_line_event_get_fd(l), where);
  return InputRequest(std::move(impl));
}

OutputRequest Chip::request_output(unsigned offset, bool active_low, bool initial_active,
                                   const std::string& consumer) {
  gpiod_line* l = impl_->line(offset);
  if (gpiod_line_request_output_flags(l, consumer.c_str(), request_flags(Bias::as_is, active_low),
                                      initial_active ? 1 : 0) < 0)
    throw SystemError(detail::line_where(impl_->path, offset), "cannot request the line as output",
                      errno);
  auto impl = std::make_unique<OutputRequest::Impl>();
  impl->chip = impl_->chip;
  impl->line = l;
  return OutputRequest(std::move(impl));
}

InputRequest::InputRequest(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
InputRequest::InputRequest(InputRequest&&) noexcept = default;
InputRequest& InputRequest::operator=(InputRequest&&) noexcept = default;
InputRequest::~InputRequest() = default;

int InputRequest::fd() const {
  return gpiod_line_event_get_fd(impl_->line);
}

int InputRequest::read_edges(std::span<LevelChange> out) noexcept {
  std::array<gpiod_line_event, 16> events{};
  const unsigned max = static_cast<unsigned>(std::min(out.size(), events.size()));
  const int n = gpiod_line_event_read_fd_multiple(fd(), events.data(), max);
  if (n < 0)
    return errno == EAGAIN ? 0 : -errno;
  for (int i = 0; i < n; ++i) {
    const auto& e = events[static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(i)] = {
        static_cast<std::int64_t>(e.ts.tv_sec) * 1'000'000'000 + e.ts.tv_nsec,
        e.event_type == GPIOD_LINE_EVENT_RISING_EDGE};
  }
  return n;
}

int InputRequest::value() noexcept {
  const int v = gpiod_line_get_value(impl_->line);
  return v < 0 ? -errno : v;
}

std::chrono::microseconds InputRequest::kernel_debounce() const {
  return std::chrono::microseconds(0);
}
std::uint64_t InputRequest::lost_edges() const {
  return 0;
}

OutputRequest::OutputRequest(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OutputRequest::OutputRequest(OutputRequest&&) noexcept = default;
OutputRequest& OutputRequest::operator=(OutputRequest&&) noexcept = default;
OutputRequest::~OutputRequest() = default;

int OutputRequest::set(bool active) noexcept {
  return gpiod_line_set_value(impl_->line, active ? 1 : 0) < 0 ? -errno : 0;
}

std::string libgpiod_version() {
  return std::string("libgpiod ") + gpiod_version_string();
}
int libgpiod_generation() {
  return 1;
}

bool is_gpiochip_device(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

}  // namespace accelcal::gpio
