// accelcal-mqtt end to end: the real accelcald on its simulated sensor, a real Mosquitto on
// 127.0.0.1 and a free port, and a real subscriber (libmosquitto). What a person running
// boards from a dashboard relies on: the retained state, every sample in the batches, and
// what happens when the broker goes away.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <thread>

#include "bridge_fixture.hpp"
#include "mosquitto_broker.hpp"

namespace accelcal::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

const std::string kBase = "test/accelcal/";

// Missing seqs between the first and last received (duplicates from QoS 1 re-sends removed).
std::uint64_t missing_between(std::vector<std::uint64_t> seqs) {
  std::sort(seqs.begin(), seqs.end());
  seqs.erase(std::unique(seqs.begin(), seqs.end()), seqs.end());
  if (seqs.empty())
    return 0;
  return seqs.back() - seqs.front() + 1 - seqs.size();
}

TEST(BridgeBroker, RetainedStateReachesALateSubscriberAndOfflineOnStop) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 100));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker");
  auto bridge =
      start_bridge(dir.path(), "bridge", bridge_config(daemon.socket_path(), broker.port(), "b1"));
  {
    MqttSubscriber early(broker.port(), kBase + "b1/#", transient("early"));
    ASSERT_TRUE(early.wait_for_topic(kBase + "b1/samples", 10s)) << bridge->log();
  }
  MqttSubscriber late(broker.port(), kBase + "b1/#", transient("late"));
  auto status = late.wait_for(
      [](const Received& r) { return r.topic == kBase + "b1/status" && r.retained; }, 5s);
  ASSERT_TRUE(status) << bridge->log();
  const auto s = nlohmann::json::parse(status->payload);
  EXPECT_EQ(s.at("class"), "STATUS");
  EXPECT_EQ(s.at("state"), "streaming");
  EXPECT_EQ(s.at("sensor_kind"), "sim");
  EXPECT_DOUBLE_EQ(s.at("rate_hz").get<double>(), 100.0);
  auto calibration = late.wait_for(
      [](const Received& r) { return r.topic == kBase + "b1/calibration" && r.retained; }, 5s);
  ASSERT_TRUE(calibration);
  EXPECT_EQ(nlohmann::json::parse(calibration->payload).at("class"), "CALIBRATION");
  auto online = late.wait_for([](const Received& r) { return r.topic == kBase + "b1/online"; }, 5s);
  ASSERT_TRUE(online);
  EXPECT_TRUE(online->retained);
  EXPECT_EQ(online->payload, "true");
  auto health = late.wait_for([](const Received& r) { return r.topic == kBase + "b1/health"; }, 5s);
  ASSERT_TRUE(health);
  EXPECT_EQ(nlohmann::json::parse(health->payload).at("daemon"), "connected");

  // A batch: samples in seq order, acc near 1 g (the simulated board lies still).
  auto batch = late.wait_for([](const Received& r) { return r.topic == kBase + "b1/samples"; }, 5s);
  ASSERT_TRUE(batch);
  const auto b = nlohmann::json::parse(batch->payload);
  ASSERT_GT(b.at("count").get<int>(), 0);
  EXPECT_EQ(b.at("samples").size(), b.at("count").get<std::size_t>());
  EXPECT_EQ(b.at("samples")[0][0].get<std::uint64_t>(), b.at("first_seq").get<std::uint64_t>());
  const auto& mean = b.at("mean");
  const double g = std::hypot(mean[0].get<double>(), mean[1].get<double>(), mean[2].get<double>());
  EXPECT_NEAR(g, 9.81, 0.6);

  bridge->signal(SIGTERM);
  EXPECT_EQ(bridge->wait_exit(10s), 0) << bridge->log();
  MqttSubscriber after(broker.port(), kBase + "b1/online", transient("after"));
  auto offline = after.wait_for([](const Received& r) { return r.retained; }, 5s);
  ASSERT_TRUE(offline);
  EXPECT_EQ(offline->payload, "false");
}

// The gyro on ([sensor] gyro = true): the bridge asks a 1.6 daemon for ACS2 records, and each
// batch row carries the corrected rate after the acceleration, with gyro_mean beside mean.
TEST(BridgeBroker, TheGyroReachesTheBatchesWhenTheDaemonHasIt) {
  TempDir dir("accelcal-mqtt");
  std::string config = realtime_sim_config(dir.path(), 100);
  config.replace(config.find("[sensor]\n"), 9, "[sensor]\ngyro = true\n");
  DaemonProcess daemon(dir.path(), config);
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker");
  auto bridge =
      start_bridge(dir.path(), "bridge", bridge_config(daemon.socket_path(), broker.port(), "b1"));
  MqttSubscriber sub(broker.port(), kBase + "b1/samples", transient("gyro"));
  auto batch = sub.wait_for_topic(kBase + "b1/samples", 10s);
  ASSERT_TRUE(batch) << bridge->log();
  const auto b = nlohmann::json::parse(batch->payload);
  ASSERT_GT(b.at("count").get<int>(), 0);
  const double twenty_dps = 20.0 * 3.14159265358979 / 180.0;
  for (const auto& row : b.at("samples")) {
    ASSERT_EQ(row.size(), 8u) << row.dump();
    for (int axis = 0; axis < 3; ++axis)  // still: the zero-rate offset, within the datasheet's
      EXPECT_LT(std::abs(row[5 + axis].get<double>()), twenty_dps);
  }
  ASSERT_TRUE(b.contains("gyro_mean")) << batch->payload;
  double mean_z = 0.0;
  for (const auto& row : b.at("samples"))
    mean_z += row[7].get<double>() / static_cast<double>(b.at("samples").size());
  EXPECT_NEAR(b.at("gyro_mean")[2].get<double>(), mean_z, 1e-6);
  bridge->signal(SIGTERM);
  EXPECT_EQ(bridge->wait_exit(10s), 0) << bridge->log();
}

TEST(BridgeBroker, BrokerDownAtStartThenUp) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 50));
  ASSERT_TRUE(daemon.wait_ready());
  const int port = free_loopback_port();
  auto bridge = start_bridge(dir.path(), "bridge", bridge_config(daemon.socket_path(), port, "b1"));
  std::this_thread::sleep_for(2s);
  ASSERT_TRUE(bridge->running()) << bridge->log();
  EXPECT_NE(bridge->log().find("cannot connect"), std::string::npos) << bridge->log();
  MosquittoBroker broker(dir / "broker", {}, port);
  const auto up = Clock::now();
  MqttSubscriber sub(port, kBase + "b1/status", transient("s"));
  auto status = sub.wait_for([](const Received&) { return true; }, 10s);
  ASSERT_TRUE(status) << bridge->log();
  EXPECT_LT(status->at - up, 5s);
}

// The queue holds 5 sample messages; a broker away for 3 s (30 messages at 10/s) costs the
// oldest 25, and health counts exactly the samples that never arrived.
TEST(BridgeBroker, BoundedQueueDropsOldestSamplesAndCountsThem) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 200));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker");
  auto bridge =
      start_bridge(dir.path(), "bridge",
                   bridge_config(daemon.socket_path(), broker.port(), "b1",
                                 "[samples]\nqueue_messages = 5\n[health]\ninterval_s = 0.5\n"));
  MqttSubscriber sub(broker.port(), kBase + "b1/#");
  ASSERT_TRUE(sub.wait_for_topic(kBase + "b1/samples", 10s)) << bridge->log();
  std::this_thread::sleep_for(1s);
  // Stopped (SIGTERM) rather than SIGKILLed: the broker then saves this test's subscriber
  // session, which must hold what the bridge re-sends before the subscriber is back. A SIGKILL
  // loses up to a second of that session (the subscriber's loss, not the bridge's).
  broker.stop();
  std::this_thread::sleep_for(3s);
  broker.start();
  std::this_thread::sleep_for(3s);
  bridge->signal(SIGTERM);
  ASSERT_EQ(bridge->wait_exit(10s), 0) << bridge->log();
  std::this_thread::sleep_for(500ms);
  const auto messages = sub.messages();
  const auto missing = missing_between(batch_seqs(messages, kBase + "b1/samples"));
  const auto health = last_json(messages, kBase + "b1/health");
  ASSERT_FALSE(health.is_null());
  EXPECT_GT(missing, 100u);  // ~25 messages of 20 samples
  EXPECT_EQ(health.at("samples_dropped").get<std::uint64_t>(), missing) << health.dump();
  EXPECT_GE(health.at("broker_connects").get<int>(), 2);
  // Events are never dropped: the daemon_connected event of the start is there once.
  EXPECT_EQ(std::count_if(messages.begin(), messages.end(),
                          [](const Received& r) {
                            return r.topic == kBase + "b1/event" &&
                                   r.payload.find("daemon_connected") != std::string::npos;
                          }),
            1);
}

// 60 s at 1 kHz, 10 batches per second; the broker is stopped 25 s in and restarted 2 s later.
// Every sample the daemon published arrives (the queue holds 60 s); the bridge is back within 5 s
// of the restart.
TEST(BridgeBrokerLong, EverySampleOfAMinuteAt1kHzThroughABrokerRestart) {
  TempDir dir("accelcal-mqtt");
  DaemonProcess daemon(dir.path(), realtime_sim_config(dir.path(), 1000));
  ASSERT_TRUE(daemon.wait_ready());
  MosquittoBroker broker(dir / "broker");
  auto bridge = start_bridge(
      dir.path(), "bridge",
      bridge_config(daemon.socket_path(), broker.port(), "b1",
                    "[samples]\nrate_hz = 10\nmax_batch = 200\n[health]\ninterval_s = 1\n"));
  MqttSubscriber sub(broker.port(), kBase + "b1/#");
  auto first = sub.wait_for_topic(kBase + "b1/samples", 10s);
  ASSERT_TRUE(first) << bridge->log();
  const auto start = Clock::now();
  std::this_thread::sleep_for(25s);
  // Stopped (SIGTERM) rather than SIGKILLed: the broker then saves this test's subscriber
  // session, which must hold what the bridge re-sends before the subscriber is back. A SIGKILL
  // loses up to a second of that session (the subscriber's loss, not the bridge's).
  broker.stop();
  std::this_thread::sleep_for(2s);
  broker.start();
  const auto restarted = Clock::now();
  std::this_thread::sleep_until(start + 60s);
  bridge->signal(SIGTERM);
  ASSERT_EQ(bridge->wait_exit(10s), 0) << bridge->log();
  std::this_thread::sleep_for(1s);

  const auto messages = sub.messages();
  // Reconnected: a health message with broker_connects 2 came within 5 s of the restart.
  auto back = std::find_if(messages.begin(), messages.end(), [&](const Received& r) {
    return r.topic == kBase + "b1/health" && r.at > restarted &&
           nlohmann::json::parse(r.payload).at("broker_connects").get<int>() >= 2;
  });
  ASSERT_NE(back, messages.end()) << bridge->log();
  EXPECT_LT(back->at - restarted, 5s);

  auto seqs = batch_seqs(messages, kBase + "b1/samples");
  std::sort(seqs.begin(), seqs.end());
  seqs.erase(std::unique(seqs.begin(), seqs.end()), seqs.end());
  ASSERT_FALSE(seqs.empty());
  const auto health = last_json(messages, kBase + "b1/health");
  EXPECT_GE(seqs.size(), 59000u);  // 60 s at 1 kHz
  // The bridge loses nothing: every gap in what arrived is one in the daemon's own stream
  // (sensor_gap_samples: the simulated chip's FIFO overflowing while the daemon was descheduled,
  // 134 samples in one clean-clone CI run of 25 Dec 2026, other tests on both cores), not a drop.
  const auto sensor_gaps = health.at("sensor_gap_samples").get<std::uint64_t>();
  EXPECT_EQ(health.at("samples_dropped").get<std::uint64_t>(), 0u) << health.dump();
  EXPECT_EQ(missing_between(seqs), sensor_gaps) << health.dump();
  EXPECT_LT(sensor_gaps, 600u) << health.dump();  // under 1 % of the minute
}

}  // namespace
}  // namespace accelcal::test
