// The socket protocol against the real daemon: greeting, status, watch, poll, malformed and
// oversized commands, client limits, refused control commands, configuration checking.
#include <fmt/format.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "accelcal/error.hpp"
#include "common/run_program.hpp"
#include "daemon_process.hpp"
#include "protocol/codec.hpp"
#include "sensor/mpu6050.hpp"

namespace accelcal::test {
namespace {

// What accelcald and accelctl print on stdout and stderr, read as one text.
const RunOptions kCombinedOutput{.stdin_file = {}, .merge_stderr = true, .timeout = 10s};

TEST(DaemonProtocol, GreetsWithVersionAndAnswersStatus) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto raw = protocol::Connection::connect(daemon.socket_path().string());
  const auto version = raw.read_until<protocol::Version>(5s);
  ASSERT_TRUE(version);
  EXPECT_EQ(version->proto_major, protocol::kProtocolMajor);
  raw.send_line("?STATUS;\n");
  const auto status = wait_for<protocol::Status>(raw, 5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->state, "streaming");
  EXPECT_EQ(status->sensor_kind, "sim");
  EXPECT_FALSE(status->calibrated);
  EXPECT_DOUBLE_EQ(status->rate_hz, 100.0);
}

// Issue 11 item 7: STATUS carried 2 of the driver's 14 counters. Every one is there by its
// name, agrees with the fields derived from it, and is documented in docs/protocol.md; so are
// the server's.
TEST(DaemonProtocol, StatusCarriesEveryDriverAndServerCounterAsDocumented) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Sample>(c, 5s));
  c.send_line("?NOSUCH;\n?STATUS;\n");
  const auto status = wait_for<protocol::Status>(
      c, 5s, [](const auto& s) { return counter(s.server, "bad_commands") == 1u; });
  ASSERT_TRUE(status);
  std::ifstream doc(std::string(ACCELCAL_SOURCE_DIR) + "/docs/protocol.md");
  const std::string protocol_md((std::istreambuf_iterator<char>(doc)), {});
  ASSERT_FALSE(protocol_md.empty());
  const auto names = sensor::named_counters(sensor::Mpu6050Counters{});
  EXPECT_EQ(status->driver.size(), names.size());
  for (const auto& named : names) {
    EXPECT_TRUE(counter(status->driver, named.name)) << named.name << " missing from STATUS";
    EXPECT_NE(protocol_md.find(std::string("`") + named.name + "`"), std::string::npos)
        << named.name << " undocumented";
  }
  EXPECT_EQ(counter(status->driver, "samples"), status->samples);
  EXPECT_EQ(counter(status->driver, "bad_transfers"), status->sensor_errors);
  EXPECT_EQ(counter(status->driver, "resets"), status->sensor_resets);
  EXPECT_GE(counter(status->driver, "polls").value_or(0), 1u);
  EXPECT_EQ(counter(status->server, "bad_commands"), 1u);
  EXPECT_GE(counter(status->server, "accepted").value_or(0), 1u);
  EXPECT_GE(counter(status->server, "write_calls").value_or(0), 1u);
  EXPECT_EQ(counter(status->server, "internal_errors"), 0u);
  for (const auto& [name, value] : status->server)
    EXPECT_NE(protocol_md.find("`" + name + "`"), std::string::npos) << name << " undocumented";
}

// Issue 11 item 2: a FIFO batch is one event, and one event is one write call for all clients
// (one io_uring_enter; without io_uring one sendmsg per client). The daemon once flushed per
// sample: 3,007 write calls for 3,000 samples. At 1 kHz read 50 times a second (batches of 20)
// the write calls now follow the polls, not the samples.
TEST(DaemonProtocol, AFifoBatchOfTwentySamplesIsOneWriteCall) {
  TempDir dir;
  std::string config = fast_sim_config(dir.path());
  config.replace(config.find("rate_hz = 100"), 13, "rate_hz = 1000\npoll_hz = 50");
  config.replace(config.find("time_scale = 20"), 15, "time_scale = 1");
  DaemonProcess daemon(dir.path(), config);
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Sample>(c, 5s));
  const auto snapshot = [&] {
    c.send_line("?STATUS;\n");
    return wait_for<protocol::Status>(c, 5s);
  };
  const auto before = snapshot();
  ASSERT_TRUE(before);
  std::uint64_t received = 0;
  const auto until = std::chrono::steady_clock::now() + 1500ms;
  while (std::chrono::steady_clock::now() < until) {
    if (auto m = c.read(100ms); m && std::holds_alternative<protocol::Sample>(*m))
      ++received;
  }
  const auto after = snapshot();
  ASSERT_TRUE(after);
  const std::uint64_t polls = *counter(after->driver, "polls") - *counter(before->driver, "polls");
  const std::uint64_t writes =
      *counter(after->server, "write_calls") - *counter(before->server, "write_calls");
  const std::uint64_t samples = after->samples - before->samples;
  std::printf("%llu samples in %llu polls: %llu write calls\n",
              static_cast<unsigned long long>(samples), static_cast<unsigned long long>(polls),
              static_cast<unsigned long long>(writes));
  EXPECT_GE(samples, 15 * polls) << "not batches of about 20";
  EXPECT_GE(received, samples / 2);
  // One per poll, plus the reply to the second ?STATUS.
  EXPECT_LE(writes, polls + 2);
  EXPECT_GE(writes, polls / 2);
}

TEST(DaemonProtocol, WatchStreamsUncalibratedSamplesNearOneG) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true,\"raw\":true};\n");
  const auto echo = wait_for<protocol::Watch>(c, 5s);
  ASSERT_TRUE(echo);
  EXPECT_TRUE(echo->enable && echo->raw && !echo->binary);
  std::optional<std::uint64_t> last_seq;
  for (int i = 0; i < 50; ++i) {
    const auto s = wait_for<protocol::Sample>(c, 5s);
    ASSERT_TRUE(s) << daemon.log();
    EXPECT_FALSE(s->calibrated);
    ASSERT_TRUE(s->raw_g);
    const double g = std::hypot(s->acc_mps2[0], s->acc_mps2[1], s->acc_mps2[2]);
    EXPECT_NEAR(g, 9.80665, 0.15 * 9.80665);  // an uncalibrated MPU6050 is within ~10 %
    if (last_seq) {
      EXPECT_GT(s->seq, *last_seq);
    }
    last_seq = s->seq;
  }
  c.send_line("?POLL;\n");
  EXPECT_TRUE(wait_for<protocol::Sample>(c, 5s));
}

TEST(DaemonProtocol, BinaryStreamCarriesTheSameSamples) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true,\"binary\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(c, 5s));
  for (int i = 0; i < 20; ++i) {
    const auto s = wait_for<protocol::Sample>(c, 5s);
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->raw_g);
    EXPECT_NEAR(std::hypot((*s->raw_g)[0], (*s->raw_g)[1], (*s->raw_g)[2]), 1.0, 0.15);
  }
}

TEST(DaemonProtocol, MalformedCommandsGetErrorsAndTheConnectionStays) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  for (const char* bad : {"garbage\n", "?NOPE;\n", "?WATCH={\"enable\":tru};\n",
                          "?WATCH={\"colour\":true};\n", "?STATUS=1;\n"}) {
    c.send_line(bad);
    const auto error = wait_for<protocol::ErrorMessage>(c, 5s);
    ASSERT_TRUE(error) << bad;
    EXPECT_NE(error->message.find("bad command"), std::string::npos) << error->message;
  }
  c.send_line("?STATUS;\n");
  EXPECT_TRUE(wait_for<protocol::Status>(c, 5s));
}

TEST(DaemonProtocol, OversizedCommandIsRefusedAndSkipped) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?STATUS" + std::string(20000, 'x'));  // longer than max_line = 4096, no newline
  const auto error = wait_for<protocol::ErrorMessage>(c, 5s);
  ASSERT_TRUE(error);
  EXPECT_NE(error->message.find("longer than 4096"), std::string::npos) << error->message;
  c.send_line(std::string(3000, 'y') + "\n?STATUS;\n");  // the rest of that line is skipped
  EXPECT_TRUE(wait_for<protocol::Status>(c, 5s));
}

TEST(DaemonProtocol, ClientsBeyondTheLimitAreTurnedAway) {
  TempDir dir;
  std::string config = fast_sim_config(dir.path());
  config.replace(config.find("[socket]\n"), 9, "[socket]\nmax_clients = 2\n");
  DaemonProcess daemon(dir.path(), config);
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto a = daemon.connect();
  auto b = daemon.connect();
  auto third = protocol::Connection::connect(daemon.socket_path().string());
  const auto error = wait_for<protocol::ErrorMessage>(third, 5s);
  ASSERT_TRUE(error);
  EXPECT_NE(error->message.find("too many clients"), std::string::npos);
  EXPECT_THROW(third.read(2s), Error);  // then closed
  a.send_line("?STATUS;\n");
  const auto status = wait_for<protocol::Status>(a, 5s);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->clients, 2);
}

// A peer that is neither root nor in the socket's group may watch but not calibrate.
TEST(DaemonProtocol, ControlCommandsAreRefusedForAnUnprivilegedPeer) {
  if (::geteuid() != 0)
    GTEST_SKIP() << "needs root to switch to user nobody";
  const passwd* nobody = ::getpwnam("nobody");
  if (nobody == nullptr)
    GTEST_SKIP() << "no user nobody";
  TempDir dir("accelcald-test", TempDir::kTraversable);  // nobody reaches the socket in it
  std::string config = fast_sim_config(dir.path());
  config.replace(config.find("[socket]\n"), 9, "[socket]\nmode = \"0666\"\n");
  DaemonProcess daemon(dir.path(), config);
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Exit codes: 0 as expected, 10+ which step failed.
    if (::setgroups(0, nullptr) != 0 || ::setgid(nobody->pw_gid) != 0 ||
        ::setuid(nobody->pw_uid) != 0)
      ::_exit(10);
    try {
      auto c = protocol::Connection::connect(daemon.socket_path().string());
      if (!c.read_until<protocol::Version>(5s))
        ::_exit(11);
      for (const char* cmd : {"?CALIBRATE;\n", "?FINISH;\n", "?CANCEL;\n"}) {
        c.send_line(cmd);
        const auto e = wait_for<protocol::ErrorMessage>(c, 5s);
        if (!e || e->message.find("permission denied") == std::string::npos)
          ::_exit(12);
      }
      c.send_line("?STATUS;\n");
      const auto s = wait_for<protocol::Status>(c, 5s);
      ::_exit(s && s->state == "streaming" ? 0 : 13);
    } catch (...) {
      ::_exit(14);
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << daemon.log();
  // Root, on the other hand, may.
  auto root = daemon.connect();
  root.send_line("?CALIBRATE;\n");
  const auto s = wait_for<protocol::Status>(root, 5s);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->state, "calibrating");
}

// Runs `body` in a child process as user nobody with exactly `groups` as its supplementary
// groups; returns its exit status (`body`'s result; 10+ a step of the switch failed).
int as_nobody(const std::vector<gid_t>& groups, const std::function<int()>& body) {
  const passwd* nobody = ::getpwnam("nobody");
  const pid_t child = ::fork();
  if (child == 0) {
    if (::setgroups(groups.size(), groups.data()) != 0 || ::setgid(nobody->pw_gid) != 0 ||
        ::setuid(nobody->pw_uid) != 0)
      ::_exit(10);
    try {
      ::_exit(body());
    } catch (...) {
      ::_exit(14);
    }
  }
  int status = 0;
  if (child < 0 || ::waitpid(child, &status, 0) != child || !WIFEXITED(status))
    return 99;
  return WEXITSTATUS(status);
}

// ?CANCEL; with no session running: 0 when the peer may control (refused for want of a
// session), 1 when it may not ("permission denied"), 11+ otherwise.
int cancel_as_peer(const std::filesystem::path& socket) {
  auto c = protocol::Connection::connect(socket.string());
  if (!c.read_until<protocol::Version>(5s))
    return 11;
  c.send_line("?CANCEL;\n");
  const auto e = wait_for<protocol::ErrorMessage>(c, 5s);
  if (!e)
    return 12;
  if (e->message.find("permission denied") != std::string::npos)
    return 1;
  return e->message.find("no calibration is running") != std::string::npos ? 0 : 13;
}

// Issue 15 item 4: membership of [socket] group is decided from the peer's own credentials
// (SO_PEERCRED gid, SO_PEERGROUPS supplementary groups), not the account database (nobody is in
// no group there), and SIGHUP applies a changed group to the socket file and to every command.
TEST(DaemonProtocol, SocketGroupComesFromThePeersCredentialsAndAReloadAppliesIt) {
  if (::geteuid() != 0)
    GTEST_SKIP() << "needs root to switch to user nobody";
  const auto gid_of = [](const char* name) -> std::optional<gid_t> {
    const group* g = ::getgrnam(name);  // static storage: read at once
    return g ? std::optional<gid_t>(g->gr_gid) : std::nullopt;
  };
  const auto first = gid_of("dialout");
  const auto second = gid_of("floppy");
  if (::getpwnam("nobody") == nullptr || !first || !second)
    GTEST_SKIP() << "needs user nobody and groups dialout and floppy";
  const gid_t dialout = *first;
  const gid_t floppy = *second;
  TempDir dir("accelcald-test", TempDir::kTraversable);
  const auto config_with = [&](const char* group_name) {
    std::string config = fast_sim_config(dir.path());
    config.replace(config.find("[socket]\n"), 9,
                   fmt::format("[socket]\nmode = \"0666\"\ngroup = \"{}\"\n", group_name));
    return config;
  };
  DaemonProcess daemon(dir.path(), config_with("dialout"));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const auto socket = daemon.socket_path();
  const auto socket_gid = [&] {
    struct stat st {};
    return ::stat(socket.c_str(), &st) == 0 ? st.st_gid : static_cast<gid_t>(-1);
  };
  EXPECT_EQ(socket_gid(), dialout);
  EXPECT_EQ(as_nobody({dialout}, [&] { return cancel_as_peer(socket); }), 0) << daemon.log();
  EXPECT_EQ(as_nobody({floppy}, [&] { return cancel_as_peer(socket); }), 1);
  EXPECT_EQ(as_nobody({}, [&] { return cancel_as_peer(socket); }), 1);

  auto watcher = daemon.connect();
  watcher.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(watcher, 5s));
  std::ofstream(daemon.config_path()) << config_with("floppy");
  daemon.signal(SIGHUP);
  const auto reloaded = wait_for<protocol::Status>(watcher, 10s, [](const protocol::Status& s) {
    return s.message && s.message->find("configuration reloaded") != std::string::npos;
  });
  ASSERT_TRUE(reloaded) << daemon.log();
  EXPECT_EQ(socket_gid(), floppy);
  EXPECT_EQ(as_nobody({dialout}, [&] { return cancel_as_peer(socket); }), 1) << daemon.log();
  EXPECT_EQ(as_nobody({floppy}, [&] { return cancel_as_peer(socket); }), 0) << daemon.log();
}

TEST(DaemonConfig, ShippedConfigurationIsValid) {
  const auto r =
      run_program({ACCELCALD_PATH, "--config",
                   std::string(ACCELCAL_SOURCE_DIR) + "/config/accelcald.toml", "--check-config"},
                  kCombinedOutput);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("configuration OK"), std::string::npos);
}

TEST(DaemonConfig, BadConfigurationNamesFileLineAndColumn) {
  TempDir dir;
  const auto path = dir.path() / "bad.toml";
  std::ofstream(path) << "[sensor]\nkind = \"sim\"\nrate_hz = \"fast\"\n";
  auto r =
      run_program({ACCELCALD_PATH, "--config", path.string(), "--check-config"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(path.string() + ":3:11"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rate_hz"), std::string::npos) << r.out;

  std::ofstream(path) << "[socket]\npaht = \"/tmp/x\"\n";
  r = run_program({ACCELCALD_PATH, "--config", path.string(), "--check-config"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(path.string() + ":2:1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown key 'paht'"), std::string::npos) << r.out;

  std::ofstream(path) << "[calibration\n";
  r = run_program({ACCELCALD_PATH, "--config", path.string(), "--check-config"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(path.string() + ":1:"), std::string::npos) << r.out;

  // Command-line overrides are checked the same way.
  r = run_program({ACCELCALD_PATH, "--check-config", "-o", "sensor.kind=spi"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("\"spi\" is not one of"), std::string::npos) << r.out;
}

TEST(DaemonAccelctl, StatusAndShowWork) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  const std::string sock = daemon.socket_path().string();
  auto r = run_program({ACCELCTL_PATH, "--socket", sock, "status", "--json"}, kCombinedOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto status = protocol::decode(r.out);
  ASSERT_TRUE(std::holds_alternative<protocol::Status>(status));
  r = run_program({ACCELCTL_PATH, "--socket", sock, "watch", "--count", "5", "--json"},
                  kCombinedOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5 + 1);  // WATCH echo + 5
  r = run_program({ACCELCTL_PATH, "--socket", sock, "show"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 1);  // nothing stored yet
  EXPECT_NE(r.out.find("no calibration stored"), std::string::npos) << r.out;
  r = run_program({ACCELCTL_PATH, "--socket", sock, "finish"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 1);  // no session running: refused
  EXPECT_NE(r.out.find("no calibration is running"), std::string::npos) << r.out;
  r = run_program({ACCELCTL_PATH, "--socket", sock, "history"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("no earlier calibrations"), std::string::npos) << r.out;
  r = run_program({ACCELCTL_PATH, "--socket", sock, "restore", "1"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("no history entry 1 (there are 0)"), std::string::npos) << r.out;
  r = run_program({ACCELCTL_PATH, "--socket", sock, "restore", "0"}, kCombinedOutput);
  EXPECT_EQ(r.exit_code, 2) << r.out;  // usage: numbers start at 1
  r = run_program({ACCELCTL_PATH, "--socket", sock, "record", (dir.path() / "rec.csv").string(),
                   "--count", "20"},
                  kCombinedOutput);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream csv(dir.path() / "rec.csv");
  std::string line;
  int data_lines = 0;
  while (std::getline(csv, line))
    data_lines += (!line.empty() && line[0] != '#' && line[0] != 't') ? 1 : 0;
  EXPECT_EQ(data_lines, 20);
}

}  // namespace
}  // namespace accelcal::test
