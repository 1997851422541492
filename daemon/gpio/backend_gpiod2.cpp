// The libgpiod 2.x adapter. A request here owns its own fd, independent of the chip; the
// kernel debounces (uAPI v2: in hardware where the chip can, else in the kernel's own code),
// and the line info tells the period it applied.
#include <gpiod.h>

#include <array>
#include <cerrno>
#include <string_view>

#include "daemon/gpio/backend_common.hpp"
#include "daemon/gpio/chip_backend.hpp"

namespace accelcal::gpio {
namespace {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using ChipPtr = std::unique_ptr<gpiod_chip, Deleter<gpiod_chip, gpiod_chip_close>>;
using ChipInfoPtr =
    std::unique_ptr<gpiod_chip_info, Deleter<gpiod_chip_info, gpiod_chip_info_free>>;
using LineInfoPtr =
    std::unique_ptr<gpiod_line_info, Deleter<gpiod_line_info, gpiod_line_info_free>>;
using SettingsPtr =
    std::unique_ptr<gpiod_line_settings, Deleter<gpiod_line_settings, gpiod_line_settings_free>>;
using LineConfigPtr =
    std::unique_ptr<gpiod_line_config, Deleter<gpiod_line_config, gpiod_line_config_free>>;
using RequestConfigPtr =
    std::unique_ptr<gpiod_request_config, Deleter<gpiod_request_config, gpiod_request_config_free>>;
using RequestPtr =
    std::unique_ptr<gpiod_line_request, Deleter<gpiod_line_request, gpiod_line_request_release>>;
using EventBufferPtr =
    std::unique_ptr<gpiod_edge_event_buffer,
                    Deleter<gpiod_edge_event_buffer, gpiod_edge_event_buffer_free>>;

gpiod_line_bias to_gpiod(Bias bias) {
  switch (bias) {
    case Bias::as_is:
      return GPIOD_LINE_BIAS_AS_IS;
    case Bias::disabled:
      return GPIOD_LINE_BIAS_DISABLED;
    case Bias::pull_up:
      return GPIOD_LINE_BIAS_PULL_UP;
    case Bias::pull_down:
      return GPIOD_LINE_BIAS_PULL_DOWN;
  }
  return GPIOD_LINE_BIAS_AS_IS;
}

gpiod_line_edge to_gpiod(Edge edge) {
  switch (edge) {
    case Edge::rising:
      return GPIOD_LINE_EDGE_RISING;
    case Edge::falling:
      return GPIOD_LINE_EDGE_FALLING;
    case Edge::both:
      return GPIOD_LINE_EDGE_BOTH;
  }
  return GPIOD_LINE_EDGE_BOTH;
}

constexpr std::size_t kEventCapacity = 16;

}  // namespace

struct Chip::Impl {
  ChipPtr chip;
  std::string path;

  LineInfoPtr info(unsigned offset) const {
    LineInfoPtr i(gpiod_chip_get_line_info(chip.get(), offset));
    if (!i)
      throw SystemError(detail::line_where(path, offset), "cannot read the line info", errno);
    return i;
  }

  RequestPtr request(unsigned offset, gpiod_line_settings* settings, const std::string& consumer) {
    LineConfigPtr line_config(gpiod_line_config_new());
    RequestConfigPtr request_config(gpiod_request_config_new());
    if (!line_config || !request_config)
      throw SystemError(path, "out of memory", ENOMEM);
    if (gpiod_line_config_add_line_settings(line_config.get(), &offset, 1, settings) < 0)
      throw SystemError(detail::line_where(path, offset), "invalid line settings", errno);
    gpiod_request_config_set_consumer(request_config.get(), consumer.c_str());
    RequestPtr r(gpiod_chip_request_lines(chip.get(), request_config.get(), line_config.get()));
    if (!r)
      throw SystemError(detail::line_where(path, offset), "cannot request the line", errno);
    return r;
  }
};

struct InputRequest::Impl {
  RequestPtr request;
  EventBufferPtr buffer;
  unsigned offset = 0;
  std::chrono::microseconds debounce{0};
  unsigned long last_seqno = 0;
  std::uint64_t lost = 0;
};

struct OutputRequest::Impl {
  RequestPtr request;
  unsigned offset = 0;
};

Chip::Chip(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->chip.reset(gpiod_chip_open(path.c_str()));
  if (!impl_->chip)
    throw SystemError(path, "cannot open the GPIO chip", errno);
  impl_->path = path;
}
Chip::Chip(Chip&&) noexcept = default;
Chip& Chip::operator=(Chip&&) noexcept = default;
Chip::~Chip() = default;

ChipInfo Chip::info() const {
  ChipInfoPtr i(gpiod_chip_get_info(impl_->chip.get()));
  if (!i)
    throw SystemError(impl_->path, "cannot read the chip info", errno);
  return {impl_->path, gpiod_chip_info_get_name(i.get()), gpiod_chip_info_get_label(i.get()),
          static_cast<unsigned>(gpiod_chip_info_get_num_lines(i.get()))};
}

LineInfo Chip::line_info(unsigned offset) const {
  LineInfoPtr i = impl_->info(offset);
  const char* name = gpiod_line_info_get_name(i.get());
  const char* consumer = gpiod_line_info_get_consumer(i.get());
  return {offset, name ? name : "", gpiod_line_info_is_used(i.get()), consumer ? consumer : ""};
}

std::optional<unsigned> Chip::find_line(std::string_view name) const {
  const std::string n(name);
  const int offset = gpiod_chip_get_line_offset_from_name(impl_->chip.get(), n.c_str());
  if (offset < 0)
    return std::nullopt;
  return static_cast<unsigned>(offset);
}

InputRequest Chip::request_input(unsigned offset, const InputSettings& settings) {
  SettingsPtr s(gpiod_line_settings_new());
  if (!s)
    throw SystemError(impl_->path, "out of memory", ENOMEM);
  gpiod_line_settings_set_direction(s.get(), GPIOD_LINE_DIRECTION_INPUT);
  gpiod_line_settings_set_edge_detection(s.get(), to_gpiod(settings.edge));
  gpiod_line_settings_set_bias(s.get(), to_gpiod(settings.bias));
  gpiod_line_settings_set_active_low(s.get(), settings.active_low);
  gpiod_line_settings_set_event_clock(s.get(), GPIOD_LINE_CLOCK_MONOTONIC);
  gpiod_line_settings_set_debounce_period_us(s.get(),
                                             static_cast<unsigned long>(settings.debounce.count()));

  auto impl = std::make_unique<InputRequest::Impl>();
  impl->request = impl_->request(offset, s.get(), settings.consumer);
  impl->offset = offset;
  impl->buffer.reset(gpiod_edge_event_buffer_new(kEventCapacity));
  if (!impl->buffer)
    throw SystemError(impl_->path, "out of memory", ENOMEM);
  // What the kernel actually applied: it debounces in hardware or in its own code.
  LineInfoPtr info = impl_->info(offset);
  if (gpiod_line_info_is_debounced(info.get()))
    impl->debounce = std::chrono::microseconds(gpiod_line_info_get_debounce_period_us(info.get()));
  detail::set_nonblocking(gpiod_line_request_get_fd(impl->request.get()),
                          detail::line_where(impl_->path, offset));
  return InputRequest(std::move(impl));
}

OutputRequest Chip::request_output(unsigned offset, bool active_low, bool initial_active,
                                   const std::string& consumer) {
  SettingsPtr s(gpiod_line_settings_new());
  if (!s)
    throw SystemError(impl_->path, "out of memory", ENOMEM);
  gpiod_line_settings_set_direction(s.get(), GPIOD_LINE_DIRECTION_OUTPUT);
  gpiod_line_settings_set_active_low(s.get(), active_low);
  gpiod_line_settings_set_output_value(
      s.get(), initial_active ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE);
  auto impl = std::make_unique<OutputRequest::Impl>();
  impl->request = impl_->request(offset, s.get(), consumer);
  impl->offset = offset;
  return OutputRequest(std::move(impl));
}

InputRequest::InputRequest(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
InputRequest::InputRequest(InputRequest&&) noexcept = default;
InputRequest& InputRequest::operator=(InputRequest&&) noexcept = default;
InputRequest::~InputRequest() = default;

int InputRequest::fd() const {
  return gpiod_line_request_get_fd(impl_->request.get());
}

int InputRequest::read_edges(std::span<LevelChange> out) noexcept {
  const std::size_t max = std::min(out.size(), kEventCapacity);
  const int n = gpiod_line_request_read_edge_events(impl_->request.get(), impl_->buffer.get(), max);
  if (n < 0)
    return errno == EAGAIN ? 0 : -errno;
  for (int i = 0; i < n; ++i) {
    gpiod_edge_event* e =
        gpiod_edge_event_buffer_get_event(impl_->buffer.get(), static_cast<unsigned long>(i));
    const unsigned long seqno = gpiod_edge_event_get_line_seqno(e);
    if (impl_->last_seqno != 0 && seqno > impl_->last_seqno + 1)
      impl_->lost += seqno - impl_->last_seqno - 1;
    impl_->last_seqno = seqno;
    out[static_cast<std::size_t>(i)] = {
        static_cast<std::int64_t>(gpiod_edge_event_get_timestamp_ns(e)),
        gpiod_edge_event_get_event_type(e) == GPIOD_EDGE_EVENT_RISING_EDGE};
  }
  return n;
}

int InputRequest::value() noexcept {
  const gpiod_line_value v = gpiod_line_request_get_value(impl_->request.get(), impl_->offset);
  if (v == GPIOD_LINE_VALUE_ERROR)
    return -errno;
  return v == GPIOD_LINE_VALUE_ACTIVE ? 1 : 0;
}

std::chrono::microseconds InputRequest::kernel_debounce() const {
  return impl_->debounce;
}
std::uint64_t InputRequest::lost_edges() const {
  return impl_->lost;
}

OutputRequest::OutputRequest(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OutputRequest::OutputRequest(OutputRequest&&) noexcept = default;
OutputRequest& OutputRequest::operator=(OutputRequest&&) noexcept = default;
OutputRequest::~OutputRequest() = default;

int OutputRequest::set(bool active) noexcept {
  const int r =
      gpiod_line_request_set_value(impl_->request.get(), impl_->offset,
                                   active ? GPIOD_LINE_VALUE_ACTIVE : GPIOD_LINE_VALUE_INACTIVE);
  return r < 0 ? -errno : 0;
}

std::string libgpiod_version() {
  return std::string("libgpiod ") + gpiod_api_version();
}
int libgpiod_generation() {
  return 2;
}
bool is_gpiochip_device(const std::string& path) {
  return gpiod_is_gpiochip_device(path.c_str());
}

}  // namespace accelcal::gpio
