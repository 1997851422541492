#include <gtest/gtest.h>

#include <string>

#include "accelcal/error.hpp"
#include "daemon/gpio/gpio_config.hpp"

namespace accelcal::gpio::test {
namespace {

using namespace std::chrono_literals;

GpioConfig parse(std::string_view text) {
  toml::table root = toml::parse(text, std::string_view("accelcald.toml"));
  return parse_gpio_config(root["gpio"].as_table());
}

// The error's where() for a bad document.
std::string error_where(std::string_view text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.where();
  }
  return "no error";
}

std::string error_text(std::string_view text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(GpioConfig, NoSectionMeansNoLines) {
  const GpioConfig c = parse("[sensor]\nkind = \"sim\"\n");
  EXPECT_FALSE(c.button || c.led || c.data_ready);
  EXPECT_FALSE(c.required);
}

TEST(GpioConfig, ButtonDefaultsArePullUpActiveLowAutoDebounce) {
  const GpioConfig c = parse("[gpio.button]\nline = 17\n");
  ASSERT_TRUE(c.button);
  EXPECT_EQ(c.button->address.chip, "gpiochip0");
  EXPECT_EQ(c.button->address.line, "17");
  EXPECT_EQ(c.button->bias, Bias::pull_up);
  EXPECT_TRUE(c.button->active_low);
  EXPECT_EQ(c.button->debounce_mode, DebounceMode::automatic);
  EXPECT_EQ(c.button->long_press, 2000ms);
}

TEST(GpioConfig, EveryKeyIsRead) {
  const GpioConfig c = parse(R"(
[gpio]
chip = "pinctrl-bcm2711"
required = true
consumer = "cal"
[gpio.button]
line = "GPIO17"
bias = "pull-down"
active_low = false
debounce_ms = 12
debounce = "software"
long_press_ms = 1500
[gpio.led]
chip = 1
line = 27
active_low = true
[gpio.data_ready]
line = 22
edge = "falling"
bias = "disabled"
)");
  EXPECT_TRUE(c.required);
  EXPECT_EQ(c.consumer, "cal");
  ASSERT_TRUE(c.button && c.led && c.data_ready);
  EXPECT_EQ(c.button->address.chip, "pinctrl-bcm2711");
  EXPECT_EQ(c.button->address.line, "GPIO17");
  EXPECT_EQ(c.button->bias, Bias::pull_down);
  EXPECT_FALSE(c.button->active_low);
  EXPECT_EQ(c.button->debounce, 12ms);
  EXPECT_EQ(c.button->debounce_mode, DebounceMode::software);
  EXPECT_EQ(c.button->long_press, 1500ms);
  EXPECT_EQ(c.led->address.chip, "1");
  EXPECT_EQ(c.led->address.line, "27");
  EXPECT_TRUE(c.led->active_low);
  EXPECT_EQ(c.data_ready->edge, Edge::falling);
  EXPECT_EQ(c.data_ready->bias, Bias::disabled);
  EXPECT_EQ(c.data_ready->address.chip, "pinctrl-bcm2711");
}

TEST(GpioConfig, ErrorsPointAtFileLineAndColumn) {
  EXPECT_EQ(error_where("[gpio.button]\nline = 3\nbias = \"pullup\"\n"), "accelcald.toml:3:8");
  EXPECT_EQ(error_where("[gpio]\n\n[gpio.led]\nline = 1\ncolour = 2\n"), "accelcald.toml:5:10");
  EXPECT_EQ(error_where("[gpio.button]\nline = 3\ndebounce_ms = \"30\"\n"), "accelcald.toml:3:15");
}

TEST(GpioConfig, ErrorsSayWhatIsWrongAndWhatIsAllowed) {
  const std::string bias = error_text("[gpio.button]\nline = 3\nbias = \"pullup\"\n");
  EXPECT_NE(bias.find("button.bias"), std::string::npos) << bias;
  EXPECT_NE(bias.find("\"pull-up\""), std::string::npos) << bias;
  const std::string unknown = error_text("[gpio.led]\nline = 1\ncolour = 2\n");
  EXPECT_NE(unknown.find("led.colour: unknown key"), std::string::npos) << unknown;
  const std::string missing = error_text("[gpio.button]\nbias = \"pull-up\"\n");
  EXPECT_NE(missing.find("button.line: missing"), std::string::npos) << missing;
  const std::string range = error_text("[gpio.button]\nline = 1\nlong_press_ms = 5\n");
  EXPECT_NE(range.find("out of range"), std::string::npos) << range;
  const std::string negative = error_text("[gpio.button]\nline = -4\n");
  EXPECT_NE(negative.find("out of range"), std::string::npos) << negative;
}

}  // namespace
}  // namespace accelcal::gpio::test
