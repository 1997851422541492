// The gpsd-dialect listener read by Debian's own gpsd clients, unchanged: gpspipe -w
// (gpsd-clients, libgps) and a python3-gps program. Skipped where they are not installed.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "bridge_fixture.hpp"
#include "common/run_program.hpp"
#include "mosquitto_broker.hpp"

namespace accelcal::test {
namespace {

using namespace std::chrono_literals;

constexpr const char* kGpspipe = "/usr/bin/gpspipe";
constexpr const char* kDebianPython = "/usr/bin/python3";  // the one python3-gps installs into

struct GpsdBridge {
  TempDir dir{"accelcal-gpsd"};
  DaemonProcess daemon{dir.path(), realtime_sim_config(dir.path(), 100)};
  int gpsd_port = free_loopback_port();
  std::unique_ptr<ChildProcess> bridge;

  GpsdBridge() {
    if (!daemon.wait_ready())
      throw std::runtime_error("accelcald did not start: " + daemon.log());
    // No broker at all: the gpsd side works on its own.
    bridge = start_bridge(dir.path(), "bridge",
                          bridge_config(daemon.socket_path(), free_loopback_port(), "b1",
                                        fmt::format("[samples]\nmode = \"off\"\n[gpsd]\nenable = "
                                                    "true\nport = {}\n",
                                                    gpsd_port)));
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!port_accepts(gpsd_port) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(20ms);
  }
};

TEST(BridgeGpsd, GpspipeReadsAttObjects) {
  if (!std::filesystem::exists(kGpspipe))
    GTEST_SKIP() << "gpspipe (Debian gpsd-clients) is not installed";
  GpsdBridge g;
  auto run = run_program({kGpspipe, "-w", "-n", "40", "127.0.0.1:" + std::to_string(g.gpsd_port)},
                         time_limit(20s));
  ASSERT_EQ(run.exit_code, 0) << run.err << g.bridge->log();
  std::istringstream lines(run.out);
  std::string line;
  int att = 0;
  bool version = false, devices = false, watch = false;
  while (std::getline(lines, line)) {
    if (line.empty())
      continue;
    const auto j = nlohmann::json::parse(line);
    const std::string cls = j.at("class");
    version |= cls == "VERSION";
    devices |= cls == "DEVICES";
    watch |= cls == "WATCH" && j.at("enable") == true;
    if (cls != "ATT")
      continue;
    ++att;
    const double x = j.at("acc_x"), y = j.at("acc_y"), z = j.at("acc_z");
    EXPECT_NEAR(std::hypot(x, y, z), 9.81, 0.6) << line;
    EXPECT_NEAR(j.at("acc_len").get<double>(), std::hypot(x, y, z), 1e-5);
    EXPECT_EQ(j.at("device"), "b1");
    EXPECT_EQ(j.at("time").get<std::string>().size(), 24u) << line;  // 2026-12-17T12:00:00.123Z
  }
  EXPECT_TRUE(version && devices && watch) << run.out;
  EXPECT_GE(att, 30) << run.out;
}

TEST(BridgeGpsd, Python3GpsClientReadsAccelerations) {
  if (!std::filesystem::exists(kDebianPython) ||
      run_program({kDebianPython, "-c", "import gps"}, time_limit(20s)).exit_code != 0)
    GTEST_SKIP() << "python3-gps is not installed";
  GpsdBridge g;
  const auto script = g.dir / "read_att.py";
  spit(script, R"(import sys
import gps
session = gps.gps(host="127.0.0.1", port=sys.argv[1], mode=gps.WATCH_ENABLE | gps.WATCH_JSON)
count = 0
for report in session:
    if report["class"] == "ATT":
        print(report.acc_x, report.acc_y, report.acc_z, report["time"])
        count += 1
        if count == 20:
            break
)");
  auto run =
      run_program({kDebianPython, script.string(), std::to_string(g.gpsd_port)}, time_limit(20s));
  ASSERT_EQ(run.exit_code, 0) << run.err << g.bridge->log();
  std::istringstream lines(run.out);
  double x, y, z;
  std::string time;
  int n = 0;
  while (lines >> x >> y >> z >> time) {
    EXPECT_NEAR(std::hypot(x, y, z), 9.81, 0.6);
    ++n;
  }
  EXPECT_EQ(n, 20) << run.out;
}

TEST(BridgeGpsd, GarbageRequestsGetErrorsAndTheListenerStaysUp) {
  GpsdBridge g;
  const auto script = g.dir / "garbage.py";
  // Raw socket, standard library only: garbage, an unknown request, a bad WATCH, then a good one.
  spit(script, R"(import socket, sys
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=5)
s.sendall(b"hello\n?NOSUCH;\n?WATCH={bad json};\n\x00\xff\n?WATCH={\"enable\":true,\"json\":true};\n")
data = b""
while data.count(b'"class":"ATT"') < 3:
    chunk = s.recv(65536)
    if not chunk:
        break
    data += chunk
for line in data.split(b"\r\n"):
    if line:
        print(line.decode("utf-8", "replace"))
)");
  auto run =
      run_program({kDebianPython, script.string(), std::to_string(g.gpsd_port)}, time_limit(20s));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("Unrecognized request 'hello'"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("Unrecognized request 'NOSUCH'"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("bad JSON"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"class\":\"ATT\""), std::string::npos) << run.out;
  EXPECT_TRUE(g.bridge->running()) << g.bridge->log();
}

}  // namespace
}  // namespace accelcal::test
