// accelcal-mqtt against bad input and failing peers: a wrong password, a credentials file
// others can read, an invalid prefix, an unreachable broker, garbage on the command topic, a
// daemon that restarts; TLS with a password; and a fleet of 50 boards on one broker.
#include <gtest/gtest.h>
#include <mosquitto.h>
#include <signal.h>
#include <sys/stat.h>

#include <set>
#include <thread>

#include "bridge_fixture.hpp"
#include "common/run_program.hpp"
#include "mosquitto_broker.hpp"

namespace accelcal::test {
namespace {

using namespace std::chrono_literals;
const std::string kBase = "test/accelcal/";

std::filesystem::path write_credentials(const std::filesystem::path& dir, const std::string& user,
                                        const std::string& password, mode_t mode = 0600) {
  const auto file = dir / "credentials.toml";
  spit(file, fmt::format("username = \"{}\"\npassword = \"{}\"\n", user, password));
  ::chmod(file.c_str(), mode);
  return file;
}

// The bridge's configuration text with more keys in its [broker] table.
std::string with_broker_keys(std::string text, const std::string& keys) {
  text.replace(text.find("[broker]\n"), 9, "[broker]\n" + keys);
  return text;
}

// Publishes one message with a short-lived libmosquitto client (authenticated as `user`).
void publish_once(int port, const std::string& topic, const std::string& payload,
                  const std::string& user = "", const std::string& password = "") {
  mosquitto_lib_init();
  mosquitto* m = mosquitto_new(nullptr, true, nullptr);
  if (!user.empty())
    mosquitto_username_pw_set(m, user.c_str(), password.c_str());
  ASSERT_EQ(mosquitto_connect(m, "127.0.0.1", port, 10), MOSQ_ERR_SUCCESS);
  int mid = 0;
  ASSERT_EQ(mosquitto_publish(m, &mid, topic.c_str(), static_cast<int>(payload.size()),
                              payload.data(), 1, false),
            MOSQ_ERR_SUCCESS);
  for (int i = 0; i < 20; ++i)
    mosquitto_loop(m, 50, 1);
  mosquitto_disconnect(m);
  mosquitto_destroy(m);
  mosquitto_lib_cleanup();
}

TEST(BridgeFaults, WrongPasswordIsAClearErrorAndExit1) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 20));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker", with_password("board", "right"));
  const auto creds = write_credentials(dir.path(), "board", "wrong");
  auto bridge =
      start_bridge(dir.path(), "bridge",
                   with_broker_keys(bridge_config(daemon.socket_path(), broker.port(), "b1"),
                                    fmt::format("credentials_file = \"{}\"\n", creds.string())));
  const auto code = bridge->wait_exit(15s);
  ASSERT_TRUE(code) << bridge->log();
  EXPECT_EQ(*code, 1);
  EXPECT_NE(bridge->log().find("refused the login of user 'board'"), std::string::npos)
      << bridge->log();
}

TEST(BridgeFaults, CredentialsReadableByOthersAreRefusedAtStartWithExit2) {
  TempDir dir("accelcal-mqtt");
  const auto creds = write_credentials(dir.path(), "board", "pw", 0644);
  spit(dir / "b.toml",
       with_broker_keys(bridge_config(dir / "none.sock", 1883, "b1"),
                        fmt::format("credentials_file = \"{}\"\n", creds.string())));
  auto run =
      run_program({ACCELCAL_MQTT_PATH, "--config", (dir / "b.toml").string(), "--check-config"},
                  merged_output(10s));
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("mode 0644"), std::string::npos) << run.out;
}

TEST(BridgeFaults, InvalidPrefixIsRefusedWithFileLineKeyAndExit2) {
  TempDir dir("accelcal-mqtt");
  auto text = bridge_config(dir / "none.sock", 1883, "b1");
  text.replace(text.find("prefix = \"test/accelcal\""), 24, "prefix = \"test/+/x\"");
  spit(dir / "b.toml", text);
  auto run =
      run_program({ACCELCAL_MQTT_PATH, "--config", (dir / "b.toml").string()}, merged_output(10s));
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("b.toml:9:10: [topics] prefix \"test/+/x\" contains a wildcard"),
            std::string::npos)
      << run.out;
}

TEST(BridgeFaults, UnreachableBrokerAndAbsentDaemonAreRetriedNotFatal) {
  TempDir dir("accelcal-mqtt");
  auto bridge = start_bridge(dir.path(), "bridge",
                             bridge_config(dir / "no-daemon.sock", free_loopback_port(), "b1"));
  std::this_thread::sleep_for(3s);
  ASSERT_TRUE(bridge->running()) << bridge->log();
  const auto log = bridge->log();
  EXPECT_NE(log.find("cannot connect"), std::string::npos) << log;
  EXPECT_NE(log.find("no-daemon.sock"), std::string::npos) << log;
  bridge->signal(SIGTERM);
  EXPECT_EQ(bridge->wait_exit(10s), 0);
}

TEST(BridgeFaults, TlsWithAPassword) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 100));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker", with_password("board", "pw", true));
  const auto creds = write_credentials(dir.path(), "board", "pw");
  auto bridge = start_bridge(
      dir.path(), "bridge",
      with_broker_keys(bridge_config(daemon.socket_path(), broker.port(), "b1"),
                       fmt::format("credentials_file = \"{}\"\ntls = true\nca_file = \"{}\"\n",
                                   creds.string(), broker.ca_file().string())));
  MqttSubscriber sub(broker.port(), kBase + "b1/#",
                     transient("tls-sub", "board", "pw", broker.ca_file().string()));
  ASSERT_TRUE(sub.wait_for_topic(kBase + "b1/status", 15s)) << bridge->log() << broker.log();
  ASSERT_TRUE(sub.wait_for_topic(kBase + "b1/samples", 5s)) << bridge->log();
  EXPECT_NE(bridge->log().find("connected (MQTT 5, user board)"), std::string::npos)
      << bridge->log();
  bridge->signal(SIGTERM);
  EXPECT_EQ(bridge->wait_exit(10s), 0) << bridge->log();
}

TEST(BridgeFaults, GarbageCommandsAreIgnoredAndStartIsForwarded) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker", with_password("board", "pw"));
  const auto creds = write_credentials(dir.path(), "board", "pw");
  auto bridge = start_bridge(
      dir.path(), "bridge",
      with_broker_keys(
          bridge_config(daemon.socket_path(), broker.port(), "b1", "[command]\nenable = true\n"),
          fmt::format("credentials_file = \"{}\"\n", creds.string())));
  MqttSubscriber sub(broker.port(), kBase + "b1/#", transient("cmd-sub", "board", "pw"));
  ASSERT_TRUE(sub.wait_for_topic(kBase + "b1/status", 10s)) << bridge->log();
  std::this_thread::sleep_for(500ms);  // the bridge's SUBSCRIBE follows its CONNACK
  for (const std::string& garbage : {std::string("rm -rf /"), std::string("\x00\xff\xfe", 3),
                                     std::string(100000, 'x'), std::string("{\"command\":42}")})
    publish_once(broker.port(), kBase + "b1/command", garbage, "board", "pw");
  publish_once(broker.port(), kBase + "b1/command", "start", "board", "pw");
  auto started = sub.wait_for(
      [](const Received& r) {
        return r.topic == kBase + "b1/event" &&
               r.payload.find("calibration_started") != std::string::npos;
      },
      10s);
  ASSERT_TRUE(started) << bridge->log();
  ASSERT_TRUE(bridge->running());
  const auto log = bridge->log();
  EXPECT_NE(log.find("ignored a command message 'rm -rf /'"), std::string::npos) << log;
  EXPECT_NE(log.find("(100000 bytes)"), std::string::npos) << log;
  publish_once(broker.port(), kBase + "b1/command", "cancel", "board", "pw");
  auto cancelled = sub.wait_for(
      [](const Received& r) {
        return r.topic == kBase + "b1/event" &&
               r.payload.find("calibration_cancelled") != std::string::npos;
      },
      10s);
  EXPECT_TRUE(cancelled) << bridge->log();
}

TEST(BridgeFaults, DaemonRestartIsFollowed) {
  TempDir dir("accelcal-mqtt");
  auto daemon = std::make_unique<DaemonProcess>(dir.path(), realtime_sim_config(dir.path(), 100));
  ASSERT_TRUE(daemon->wait_ready());
  MosquittoBroker broker(dir / "broker");
  auto bridge =
      start_bridge(dir.path(), "bridge", bridge_config(daemon->socket_path(), broker.port(), "b1"));
  MqttSubscriber sub(broker.port(), kBase + "b1/event", transient("ev"));
  ASSERT_TRUE(sub.wait_for(
      [](const Received& r) { return r.payload.find("daemon_connected") != std::string::npos; },
      10s))
      << bridge->log();
  daemon.reset();  // SIGTERM
  ASSERT_TRUE(sub.wait_for(
      [](const Received& r) { return r.payload.find("daemon_lost") != std::string::npos; }, 10s));
  const auto restarted = std::chrono::steady_clock::now();
  daemon = std::make_unique<DaemonProcess>(dir.path(), realtime_sim_config(dir.path(), 100));
  ASSERT_TRUE(daemon->wait_ready());
  auto again = sub.wait_for(
      [&](const Received& r) {
        return r.payload.find("daemon_connected") != std::string::npos && r.at > restarted;
      },
      10s);
  ASSERT_TRUE(again) << bridge->log();
  auto count = 0;
  for (const auto& m : sub.messages())
    count += m.payload.find("daemon_connected") != std::string::npos;
  EXPECT_EQ(count, 2) << bridge->log();
  EXPECT_TRUE(bridge->running());
}

// One daemon, 50 bridges with 50 board ids, one broker: a subscriber sees every board's
// retained status within 10 s of the bridges starting.
TEST(BridgeFleet, FiftyBoardsStatusWithinTenSeconds) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 10));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker");
  MqttSubscriber sub(broker.port(), kBase + "+/status", transient("fleet"));
  std::this_thread::sleep_for(300ms);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<ChildProcess>> bridges;
  for (int i = 0; i < 50; ++i) {
    const std::string board = fmt::format("board-{:02}", i);
    bridges.push_back(start_bridge(
        dir.path(), board,
        bridge_config(daemon.socket_path(), broker.port(), board, "[samples]\nmode = \"off\"\n")));
  }
  std::set<std::string> boards;
  sub.wait_for(
      [&](const Received& r) {
        boards.insert(r.topic);
        return boards.size() == 50;
      },
      10s);
  EXPECT_EQ(boards.size(), 50u);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

}  // namespace
}  // namespace accelcal::test
