// accelcal-mqtt's configuration and credentials: bad input names the file, line and key.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "accelcal/error.hpp"
#include "bridge_config.hpp"
#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "topic_names.hpp"

namespace accelcal::mqtt {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_config(text, "bridge.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BridgeConfig, DefaultsAndTheInstalledFileAgree) {
  const auto defaults = parse_config("[topics]\nboard_id = \"b1\"\n", "x");
  const auto installed = load_config(ACCELCAL_SOURCE_DIR "/config/accelcal-mqtt.toml");
  EXPECT_EQ(installed.broker.port, defaults.broker.port);
  EXPECT_EQ(installed.samples.mode, defaults.samples.mode);
  EXPECT_EQ(installed.samples.queue_messages, defaults.samples.queue_messages);
  EXPECT_EQ(installed.topics.prefix, "accelcal");
  EXPECT_FALSE(installed.command.enable);
  EXPECT_FALSE(installed.homeassistant.enable);
  EXPECT_FALSE(installed.topics.board_id.empty());  // the host name
  EXPECT_EQ(defaults.broker.client_id, "accelcal-b1");
}

TEST(BridgeConfig, MistakesNameFileLineAndKey) {
  EXPECT_EQ(error_of("[broker]\nport = 70000\n"),
            "bridge.toml:2:8: [broker] port: must be in [1, 65535]");
  EXPECT_EQ(error_of("[broker]\nprot = 1\n"), "bridge.toml:2:8: unknown key 'prot' in [broker]");
  EXPECT_EQ(error_of("[brokr]\n"), "bridge.toml:1:1: unknown section [brokr]");
  EXPECT_NE(error_of("[samples]\nmode = \"all\"\n").find("\"all\" is not one of: batch, mean, off"),
            std::string::npos);
  EXPECT_NE(error_of("[broker]\ntls = true\n").find("needs ca_file"), std::string::npos);
  EXPECT_NE(error_of("[command]\nenable = true\n").find("authenticated"), std::string::npos);
  EXPECT_NE(error_of("[gpsd]\naddress = \"0.0.0.0\"\n").find("not a loopback address"),
            std::string::npos);
  EXPECT_NE(error_of("[broker\n").find("bridge.toml:1:"), std::string::npos);
}

TEST(BridgeConfig, InvalidTopicPrefixesAreRefused) {
  for (const char* prefix : {"", "a/+/b", "a/#", "/a", "a/", "a//b", "$SYS/x"}) {
    const std::string text = std::string("[topics]\nprefix = \"") + prefix + "\"\n";
    const std::string error = error_of(text);
    EXPECT_NE(error.find("bridge.toml:2:10: [topics] prefix"), std::string::npos)
        << prefix << ": " << error;
  }
  EXPECT_EQ(error_of("[topics]\nprefix = \"site/hall-2\"\nboard_id = \"b1\"\n"), "");
  EXPECT_TRUE(board_id_problem("row 3"));
  EXPECT_TRUE(board_id_problem("a/b"));
  EXPECT_FALSE(board_id_problem("tilt-07_b"));
  EXPECT_TRUE(prefix_problem(std::string("a\xff", 2)));
}

TEST(BridgeConfig, TopicTree) {
  TopicNames t("site/hall", "b7");
  EXPECT_EQ(t.status(), "site/hall/b7/status");
  EXPECT_EQ(t.samples(), "site/hall/b7/samples");
  EXPECT_EQ(t.online(), "site/hall/b7/online");
}

TEST(Credentials, ReadableByItsOwnerOnly) {
  test::TempDir dir("accelcal-mqtt-cred");
  const auto file = dir / "credentials";
  test::spit(file, "username = \"board\"\npassword = \"s3cret\"\n");
  ::chmod(file.c_str(), 0644);
  try {
    load_credentials(file);
    FAIL() << "a world-readable credentials file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mode 0644"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
  ::chmod(file.c_str(), 0640);
  EXPECT_THROW(load_credentials(file), Error);
  ::chmod(file.c_str(), 0600);
  const auto c = load_credentials(file);
  EXPECT_EQ(c.username, "board");
  EXPECT_EQ(c.password, "s3cret");
  test::spit(file, "user = \"board\"\n");
  EXPECT_THROW(load_credentials(file), Error);
  EXPECT_THROW(load_credentials(dir / "absent"), SystemError);
}

}  // namespace
}  // namespace accelcal::mqtt
