// Input from outside that is hostile or just unlucky (issue 15): numbers no double can hold, in
// a command, in the stored calibration, in a reply. The daemon keeps serving; the tools exit
// with a clear message.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <cstring>
#include <fstream>
#include <thread>

#include "accelcal/error.hpp"
#include "accelcal/unique_fd.hpp"
#include "common/files.hpp"
#include "common/run_program.hpp"
#include "daemon_process.hpp"
#include "io/calibration_json.hpp"

namespace accelcal::test {
namespace {

const RunOptions kCombinedOutput{.stdin_file = {}, .merge_stderr = true, .timeout = 10s};

// The text of a valid stored calibration with 1e400 as its first bias element.
std::string calibration_with_overflowing_number() {
  std::string text = io::calibration_to_text(Calibration::nominal(InputUnits::kG));
  const auto at = text.find("\"bias\": [");
  text.replace(at, 9, "\"bias\": [1e400, ");
  return text;
}

TEST(DaemonHostileInput, WatchWithANumberNoDoubleHoldsIsRefusedAndTheDaemonKeepsServing) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto watcher = daemon.connect();
  watcher.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(watcher, 5s));

  auto hostile = daemon.connect();
  hostile.send_line("?WATCH={\"enable\":1e400};\n");
  const auto error = wait_for<protocol::ErrorMessage>(hostile, 5s);
  ASSERT_TRUE(error) << daemon.log();
  EXPECT_NE(error->message.find("overflow"), std::string::npos) << error->message;
  // The same client, and everyone else, is still served.
  hostile.send_line("?STATUS;\n");
  EXPECT_TRUE(wait_for<protocol::Status>(hostile, 5s)) << daemon.log();
  EXPECT_TRUE(wait_for<protocol::Sample>(watcher, 5s));
  EXPECT_FALSE(daemon.wait_exit(100ms)) << daemon.log();
  EXPECT_EQ(daemon.log().find("internal error"), std::string::npos) << daemon.log();
}

TEST(DaemonHostileInput, StoredCalibrationWithANumberNoDoubleHoldsIsMovedAsideAtStart) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "state");
  const std::string text = calibration_with_overflowing_number();
  spit(dir.path() / "state" / "calibration.json", text);
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  const auto status = ask_status(c);
  ASSERT_TRUE(status);
  EXPECT_FALSE(status->calibrated);
  ASSERT_TRUE(status->calibration_note) << daemon.log();
  EXPECT_NE(status->calibration_note->find("number overflow"), std::string::npos)
      << *status->calibration_note;
  EXPECT_NE(status->calibration_note->find("moved aside"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "state" / "calibration.json"));
}

TEST(DaemonHostileInput, SighupWithAStoredNumberNoDoubleHoldsKeepsTheDaemonRunning) {
  TempDir dir;
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?WATCH={\"enable\":true};\n");
  ASSERT_TRUE(wait_for<protocol::Watch>(c, 5s));
  spit(daemon.state_dir() / "calibration.json", calibration_with_overflowing_number());
  daemon.signal(SIGHUP);
  const auto reloaded = wait_for<protocol::Status>(c, 10s, [](const auto& s) {
    return s.calibration_note && s.calibration_note->find("moved aside") != std::string::npos;
  });
  ASSERT_TRUE(reloaded) << daemon.log();
  EXPECT_FALSE(reloaded->calibrated);
  EXPECT_TRUE(wait_for<protocol::Sample>(c, 5s));  // still streaming
  EXPECT_FALSE(daemon.wait_exit(100ms)) << daemon.log();
}

// A stored calibration.json that is a directory, a symlink to /dev/zero or a FIFO stopped the
// start, grew memory without bound, or blocked it for ever: now refused by type, moved aside,
// and the daemon runs uncalibrated saying why.
TEST(DaemonHostileInput, SpecialFileAsStoredCalibrationStartsUncalibratedWithANote) {
  for (const std::string kind : {"directory", "symlink to /dev/zero", "FIFO"}) {
    SCOPED_TRACE(kind);
    TempDir dir;
    const auto stored = dir.path() / "state" / "calibration.json";
    std::filesystem::create_directories(dir.path() / "state");
    if (kind == "directory")
      std::filesystem::create_directory(stored);
    else if (kind == "FIFO")
      ASSERT_EQ(::mkfifo(stored.c_str(), 0600), 0);
    else
      std::filesystem::create_symlink("/dev/zero", stored);
    DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
    ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
    auto c = daemon.connect();
    const auto status = ask_status(c);
    ASSERT_TRUE(status) << daemon.log();
    EXPECT_FALSE(status->calibrated);
    ASSERT_TRUE(status->calibration_note) << daemon.log();
    EXPECT_NE(status->calibration_note->find("not a regular file"), std::string::npos)
        << *status->calibration_note;
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(stored)));
  }
}

TEST(DaemonHostileInput, StaleTemporaryFromACrashedSaveIsRemovedAtStart) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "state");
  const auto stale = dir.path() / "state" / ".calibration.json.tmp-Q1w2E3";
  spit(stale, "{ half written");
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  EXPECT_FALSE(std::filesystem::exists(stale));
}

// A calibration without sensor or quality (hand-written, or from another tool): STATUS must not
// carry "predicted_error_mg":null, accelctl watch must work, and the daemon's own ?CALIBRATION;
// reply must load again.
TEST(DaemonHostileInput, CalibrationWithoutSensorOrQualityIsServedWithoutNull) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "state");
  spit(dir.path() / "state" / "calibration.json",
       R"({"format":"accelcal-calibration","version":1,"model":"full","input_units":"g",
           "gravity_mps2":9.80665,"matrix":[[9.8,0,0],[0,9.8,0],[0,0,9.8]],
           "bias":[0.01,0,0]})");
  DaemonProcess daemon(dir.path(), fast_sim_config(dir.path()));
  ASSERT_TRUE(daemon.wait_ready()) << daemon.log();
  auto c = daemon.connect();
  c.send_line("?STATUS;\n");
  std::optional<std::string> line;
  for (int i = 0; i < 20 && !(line && line->find("\"STATUS\"") != std::string::npos); ++i)
    line = c.read_line(5s);
  ASSERT_TRUE(line) << daemon.log();
  EXPECT_EQ(line->find("null"), std::string::npos) << *line;
  EXPECT_NE(line->find("\"calibrated\":true"), std::string::npos) << *line;
  const std::string sock = daemon.socket_path().string();
  const auto watch =
      run_program({ACCELCTL_PATH, "--socket", sock, "watch", "--count", "3"}, kCombinedOutput);
  EXPECT_EQ(watch.exit_code, 0) << watch.out;
  c.send_line("?CALIBRATION;\n");
  const auto info = wait_for<protocol::CalibrationInfo>(c, 5s);
  ASSERT_TRUE(info) << daemon.log();
  EXPECT_NO_THROW(io::calibration_from_json(info->calibration, "reply")) << info->calibration;
}

// --check-config fails wherever a start would.
TEST(DaemonHostileInput, CheckConfigFailsWhereAStartWould) {
  TempDir dir;
  const auto check = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{ACCELCALD_PATH, "--check-config"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_program(args, kCombinedOutput);
  };
  const auto path = dir.path() / "c.toml";
  spit(path, "[socket]\ngroup = \"accelcal-no-such-group\"\n");
  auto r = check({"--config", path.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(path.string() + ":2:9: [socket] group"), std::string::npos) << r.out;
  spit(path, "[sensor]\nkind = \"sim\"\n[sim]\ntruth = \"/nonexistent/truth.json\"\n");
  r = check({"--config", path.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(path.string() + ":4:9: [sim] truth"), std::string::npos) << r.out;
  for (const std::string& special : {dir.path().string(), std::string("/dev/zero")}) {
    r = check({"--config", special});
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find("not a regular file"), std::string::npos) << r.out;
  }
  r = check({"-o", "sensor.rate_hz=3"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("override 'sensor.rate_hz=3'"), std::string::npos) << r.out;
  spit(path, "[gpio.button]\nline = 17\nbias = \"sideways\"\n");
  r = check({"--config", path.string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(path.string() + ":3:8"), std::string::npos) << r.out;
}

// A stand-in for accelcald on a Unix socket: greets, then answers every line with `reply`.
class FakeDaemon {
 public:
  FakeDaemon(const std::filesystem::path& path, std::string reply) : reply_(std::move(reply)) {
    listener_.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    if (::bind(listener_.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listener_.get(), 4) != 0)
      throw SystemError(path.string(), "fake daemon cannot listen", errno);
    thread_ = std::thread([this] { serve(); });
  }
  ~FakeDaemon() {
    ::shutdown(listener_.get(), SHUT_RDWR);
    thread_.join();
  }

 private:
  void serve() {
    UniqueFd client(::accept4(listener_.get(), nullptr, nullptr, SOCK_CLOEXEC));
    if (!client)
      return;
    const std::string greeting =
        R"({"class":"VERSION","release":"fake","proto_major":1,"proto_minor":1})"
        "\n";
    (void)!::write(client.get(), greeting.data(), greeting.size());
    char buffer[512];
    if (::read(client.get(), buffer, sizeof buffer) > 0)
      (void)!::write(client.get(), reply_.data(), reply_.size());
    ::shutdown(client.get(), SHUT_WR);
    while (::read(client.get(), buffer, sizeof buffer) > 0) {
    }
  }

  UniqueFd listener_;
  std::string reply_;
  std::thread thread_;
};

TEST(AccelctlHostileReply, StatusWithANumberNoDoubleHoldsIsAClearFailure) {
  TempDir dir;
  const auto sock = dir.path() / "fake.sock";
  FakeDaemon fake(sock, R"({"class":"STATUS","state":"idle","sensor":"ok","sensor_kind":"sim",)"
                        R"("calibrated":false,"rate_hz":1e400,"samples":1,"sensor_errors":0,)"
                        R"("sensor_resets":0,"clients":1})"
                        "\n");
  RunOptions options;
  options.timeout = 20s;
  const auto r = run_program({ACCELCTL_PATH, "--socket", sock.string(), "status"}, options);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("malformed JSON"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("number overflow"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace accelcal::test
