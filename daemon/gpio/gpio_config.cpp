#include "daemon/gpio/gpio_config.hpp"

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <utility>

#include "accelcal/error.hpp"

namespace accelcal::gpio {
namespace {

// "file:line:col" of a node, the whole message's anchor.
std::string position(const toml::node& node, std::string_view file) {
  const toml::source_region& src = node.source();
  std::string path = src.path ? *src.path : std::string(file.empty() ? "<config>" : file);
  return fmt::format("{}:{}:{}", path, src.begin.line, src.begin.column);
}

[[noreturn]] void fail(const toml::node& node, std::string_view file, std::string_view key,
                       const std::string& what) {
  throw Error(position(node, file), fmt::format("[gpio] {}: {}", key, what));
}

// Reads one table, checking every key is known and each has the right type.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string_view file, std::string section)
      : table_(table), file_(file), section_(std::move(section)) {}

  void only_keys(std::initializer_list<std::string_view> known) const {
    for (const auto& [key, node] : table_) {
      bool ok = false;
      for (std::string_view k : known)
        ok = ok || key.str() == k;
      if (!ok) {
        std::string list;
        for (std::string_view k : known)
          list += fmt::format("{}{}", list.empty() ? "" : ", ", k);
        fail(node, file_, qualified(key.str()), fmt::format("unknown key (known: {})", list));
      }
    }
  }

  std::optional<bool> boolean(std::string_view key) const {
    const toml::node* node = table_.get(key);
    if (node == nullptr)
      return std::nullopt;
    if (!node->is_boolean())
      fail(*node, file_, qualified(key), "must be true or false");
    return node->value<bool>();
  }

  std::optional<std::string> string(std::string_view key) const {
    const toml::node* node = table_.get(key);
    if (node == nullptr)
      return std::nullopt;
    if (!node->is_string())
      fail(*node, file_, qualified(key), "must be a string");
    return node->value<std::string>();
  }

  // A line or chip: an integer offset or a name.
  std::optional<std::string> name_or_number(std::string_view key) const {
    const toml::node* node = table_.get(key);
    if (node == nullptr)
      return std::nullopt;
    if (node->is_integer()) {
      const std::int64_t v = *node->value<std::int64_t>();
      if (v < 0 || v > 65535)
        fail(*node, file_, qualified(key), fmt::format("offset {} out of range 0..65535", v));
      return std::to_string(v);
    }
    if (!node->is_string() || node->value<std::string>()->empty())
      fail(*node, file_, qualified(key), "must be an offset (integer) or a non-empty name");
    return node->value<std::string>();
  }

  std::optional<std::chrono::milliseconds> millis(std::string_view key, std::int64_t min,
                                                  std::int64_t max) const {
    const toml::node* node = table_.get(key);
    if (node == nullptr)
      return std::nullopt;
    if (!node->is_integer())
      fail(*node, file_, qualified(key), "must be an integer number of milliseconds");
    const std::int64_t v = *node->value<std::int64_t>();
    if (v < min || v > max)
      fail(*node, file_, qualified(key), fmt::format("{} ms out of range {}..{}", v, min, max));
    return std::chrono::milliseconds(v);
  }

  // A string that must be one of `choices`; returns its index.
  template <std::size_t N>
  std::optional<std::size_t> choice(std::string_view key,
                                    const std::array<std::string_view, N>& choices) const {
    const auto value = string(key);
    if (!value)
      return std::nullopt;
    for (std::size_t i = 0; i < N; ++i)
      if (*value == choices[i])
        return i;
    std::string list;
    for (std::string_view c : choices)
      list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", c);
    fail(*table_.get(key), file_, qualified(key),
         fmt::format("\"{}\" is not one of {}", *value, list));
  }

  std::string where() const { return fmt::format("{} [{}]", position(table_, file_), section_); }
  const toml::table& table() const { return table_; }
  std::string_view file() const { return file_; }
  const std::string& section() const { return section_; }
  std::string qualified(std::string_view key) const {
    return section_ == "gpio" ? std::string(key) : fmt::format("{}.{}", section_.substr(5), key);
  }

 private:
  const toml::table& table_;
  std::string_view file_;
  std::string section_;
};

constexpr std::array<std::string_view, 4> kBiasNames{"as-is", "disabled", "pull-up", "pull-down"};
constexpr std::array<std::string_view, 3> kEdgeNames{"rising", "falling", "both"};
constexpr std::array<std::string_view, 3> kDebounceNames{"auto", "kernel", "software"};

LineAddress read_address(const TableReader& reader, const std::string& default_chip) {
  LineAddress address;
  address.chip = reader.name_or_number("chip").value_or(default_chip);
  const auto line = reader.name_or_number("line");
  if (!line)
    throw Error(reader.where(), fmt::format("[gpio] {}: missing (the line's offset or name)",
                                            reader.qualified("line")));
  address.line = *line;
  address.where =
      fmt::format("{} [{}] line = {}", position(*reader.table().get("line"), reader.file()),
                  reader.section(), address.line);
  return address;
}

const toml::table* sub_table(const TableReader& parent, std::string_view key,
                             std::string_view file) {
  const toml::node* node = parent.table().get(key);
  if (node == nullptr)
    return nullptr;
  if (!node->is_table())
    fail(*node, file, key, "must be a table ([gpio." + std::string(key) + "])");
  return node->as_table();
}

}  // namespace

GpioConfig parse_gpio_config(const toml::table* gpio, std::string_view file) {
  GpioConfig config;
  if (gpio == nullptr)
    return config;
  const TableReader top(*gpio, file, "gpio");
  top.only_keys({"chip", "required", "consumer", "button", "led", "data_ready"});
  const std::string chip = top.name_or_number("chip").value_or("gpiochip0");
  config.required = top.boolean("required").value_or(false);
  config.consumer = top.string("consumer").value_or(config.consumer);

  if (const toml::table* t = sub_table(top, "button", file)) {
    const TableReader r(*t, file, "gpio.button");
    r.only_keys({"chip", "line", "bias", "active_low", "debounce_ms", "debounce", "long_press_ms"});
    ButtonConfig b;
    b.address = read_address(r, chip);
    if (auto i = r.choice("bias", kBiasNames))
      b.bias = static_cast<Bias>(*i);
    b.active_low = r.boolean("active_low").value_or(b.active_low);
    b.debounce = r.millis("debounce_ms", 0, 1000).value_or(b.debounce);
    if (auto i = r.choice("debounce", kDebounceNames))
      b.debounce_mode = static_cast<DebounceMode>(*i);
    b.long_press = r.millis("long_press_ms", 200, 60000).value_or(b.long_press);
    if (b.long_press <= b.debounce)
      throw Error(r.where(), "[gpio] button.long_press_ms must be longer than debounce_ms");
    config.button = b;
  }
  if (const toml::table* t = sub_table(top, "led", file)) {
    const TableReader r(*t, file, "gpio.led");
    r.only_keys({"chip", "line", "active_low"});
    LedConfig l;
    l.address = read_address(r, chip);
    l.active_low = r.boolean("active_low").value_or(l.active_low);
    config.led = l;
  }
  if (const toml::table* t = sub_table(top, "data_ready", file)) {
    const TableReader r(*t, file, "gpio.data_ready");
    r.only_keys({"chip", "line", "bias", "edge"});
    DataReadyConfig d;
    d.address = read_address(r, chip);
    if (auto i = r.choice("bias", kBiasNames))
      d.bias = static_cast<Bias>(*i);
    if (auto i = r.choice("edge", kEdgeNames))
      d.edge = static_cast<Edge>(*i);
    config.data_ready = d;
  }
  return config;
}

std::string_view to_string(Bias bias) {
  return kBiasNames[static_cast<std::size_t>(bias)];
}
std::string_view to_string(Edge edge) {
  return kEdgeNames[static_cast<std::size_t>(edge)];
}
std::string_view to_string(DebounceMode mode) {
  return kDebounceNames[static_cast<std::size_t>(mode)];
}

}  // namespace accelcal::gpio
