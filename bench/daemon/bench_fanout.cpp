// accelcald fan-out at 1 kHz: the real daemon on the simulated sensor (real clock), N clients
// watching in this process (one epoll thread reading all of them). Reported per run:
//   cpu_pct  the daemon's CPU time (user + system, /proc/PID/stat) per wall time, % of one core
//   p50_us, p99_us, max_us  latency from the sample's acquisition (its t_mono) to the client
//   rss_mb   the daemon's peak resident set (VmHWM)
//   lost     samples the reading clients did not get (sequence gaps)
// Arguments: clients, stalled clients (WATCH and never read), io_uring ([socket] io_uring).
// BM_RingFanout: the same with every client reading the shared-memory sample ring
// (?WATCH={"shm":2}), one thread per client as separate programs would; `paced` readers use
// next_paced() (sleep to the daemon's cadence) instead of next() (FUTEX_WAIT).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "protocol/connection.hpp"
#include "protocol/sample_ring.hpp"

namespace {

using namespace std::chrono_literals;

std::int64_t mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Daemon {
  std::filesystem::path dir;
  pid_t pid = -1;
  std::string socket;

  explicit Daemon(bool io_uring = true) {
    std::string pattern = "/tmp/accelcald-bench-XXXXXX";
    dir = ::mkdtemp(pattern.data());
    socket = (dir / "s.sock").string();
    std::ofstream(dir / "c.toml") << "[sensor]\nkind = \"sim\"\nrate_hz = 1000\npoll_hz = 1000\n"
                                  << "[calibration]\nstate_directory = \""
                                  << (dir / "state").string()
                                  << "\"\nstart_when_uncalibrated = false\n"
                                  << "[socket]\npath = \"" << socket << "\"\nmax_clients = 256\n"
                                  << "io_uring = " << (io_uring ? "true" : "false") << "\n"
                                  << "[logging]\nlevel = \"warn\"\n";
    pid = ::fork();
    if (pid == 0) {
      const std::string config = (dir / "c.toml").string();
      ::execl(ACCELCALD_PATH, ACCELCALD_PATH, "--config", config.c_str(), nullptr);
      ::_exit(127);
    }
    for (int i = 0; i < 500 && !std::filesystem::exists(socket); ++i)
      std::this_thread::sleep_for(10ms);
  }
  ~Daemon() {
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
    std::filesystem::remove_all(dir);
  }
  double cpu_seconds() const {
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    std::istringstream fields(text.substr(text.rfind(')') + 2));
    std::string f;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && fields >> f; ++i) {
      if (i == 14)
        utime = std::stod(f);
      if (i == 15)
        stime = std::stod(f);
    }
    return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  double peak_rss_mb() const {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind("VmHWM:", 0) == 0)
        return std::stod(line.substr(6)) / 1024.0;
    }
    return 0.0;
  }
};

int connect_to(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
    std::abort();
  const char* watch = "?WATCH={\"enable\":true};\n";
  if (::write(fd, watch, std::strlen(watch)) < 0)
    std::abort();
  return fd;
}

struct Reader {
  int fd = -1;
  std::string buffer;
  std::uint64_t last_seq = 0;
  bool have_seq = false;
};

void BM_Fanout(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  const int stalled = static_cast<int>(state.range(1));
  Daemon daemon(state.range(2) != 0);
  std::vector<int> stalled_fds;
  for (int i = 0; i < stalled; ++i)
    stalled_fds.push_back(connect_to(daemon.socket));
  std::vector<Reader> readers(static_cast<std::size_t>(clients));
  const int ep = ::epoll_create1(0);
  for (std::size_t i = 0; i < readers.size(); ++i) {
    readers[i].fd = connect_to(daemon.socket);
    ::fcntl(readers[i].fd, F_SETFL, O_NONBLOCK);
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = i;
    ::epoll_ctl(ep, EPOLL_CTL_ADD, readers[i].fd, &ev);
  }
  std::vector<double> latencies_us;
  std::uint64_t lost = 0;
  for (auto _ : state) {
    // Settle (the stalled clients fill their socket buffers and start losing samples).
    const auto measure = [&](std::chrono::seconds duration, bool record) {
      const auto end = std::chrono::steady_clock::now() + duration;
      std::array<epoll_event, 64> events{};
      char chunk[65536];
      while (std::chrono::steady_clock::now() < end) {
        const int n = ::epoll_wait(ep, events.data(), 64, 100);
        const std::int64_t now = mono_ns();
        for (int e = 0; e < n; ++e) {
          Reader& r = readers[events[static_cast<std::size_t>(e)].data.u64];
          ssize_t got;
          while ((got = ::read(r.fd, chunk, sizeof chunk)) > 0)
            r.buffer.append(chunk, static_cast<std::size_t>(got));
          std::size_t start = 0, nl;
          while ((nl = r.buffer.find('\n', start)) != std::string::npos) {
            const char* line = r.buffer.data() + start;
            if (std::strncmp(line, "{\"class\":\"SAMPLE\"", 17) == 0) {
              const std::uint64_t seq =
                  std::strtoull(std::strstr(line, "\"seq\":") + 6, nullptr, 10);
              const double t = std::strtod(std::strstr(line, "\"t_mono\":") + 9, nullptr);
              if (record) {
                latencies_us.push_back(static_cast<double>(now) * 1e-3 - t * 1e6);
                if (r.have_seq && seq != r.last_seq + 1)
                  lost += seq - r.last_seq - 1;
              }
              r.last_seq = seq;
              r.have_seq = true;
            }
            start = nl + 1;
          }
          r.buffer.erase(0, start);
        }
      }
    };
    measure(3s, false);
    const double cpu0 = daemon.cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    measure(10s, true);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = daemon.cpu_seconds() - cpu0;
    std::sort(latencies_us.begin(), latencies_us.end());
    auto pct = [&](double q) {
      return latencies_us.empty()
                 ? 0.0
                 : latencies_us[static_cast<std::size_t>(q * (latencies_us.size() - 1))];
    };
    state.counters["cpu_pct"] = 100.0 * cpu / wall;
    state.counters["p50_us"] = pct(0.50);
    state.counters["p99_us"] = pct(0.99);
    state.counters["max_us"] = latencies_us.empty() ? 0.0 : latencies_us.back();
    state.counters["rss_mb"] = daemon.peak_rss_mb();
    state.counters["samples"] = static_cast<double>(latencies_us.size());
    state.counters["lost"] = static_cast<double>(lost);
  }
  for (auto& r : readers)
    ::close(r.fd);
  for (const int fd : stalled_fds)
    ::close(fd);
  ::close(ep);
}

struct Percentiles {
  std::vector<double> values;
  double at(double q) const {
    return values.empty() ? 0.0 : values[static_cast<std::size_t>(q * (values.size() - 1))];
  }
};

void BM_RingFanout(benchmark::State& state) {
  const int clients = static_cast<int>(state.range(0));
  const int stalled = static_cast<int>(state.range(1));
  const bool paced = state.range(2) != 0;  // next_paced(): no FUTEX_WAIT for the daemon to end
  Daemon daemon;
  std::vector<accelcal::protocol::Connection> connections;
  std::vector<accelcal::protocol::SampleRingReader> rings;
  for (int i = 0; i < clients + stalled; ++i) {
    auto c = accelcal::protocol::Connection::connect(daemon.socket);
    c.send_line("?WATCH={\"enable\":true,\"shm\":2};\n");
    if (!c.read_until<accelcal::protocol::SampleRing>(5s))
      std::abort();
    auto fd = c.take_received_fd();
    if (!fd)
      std::abort();
    rings.emplace_back(std::move(*fd));
    connections.push_back(std::move(c));
  }
  for (auto _ : state) {
    std::atomic<bool> recording{false}, stop{false};
    std::vector<std::vector<double>> latencies(static_cast<std::size_t>(clients));
    std::vector<std::uint64_t> lost(static_cast<std::size_t>(clients), 0);
    std::vector<std::thread> threads;
    for (int i = 0; i < clients; ++i) {
      threads.emplace_back([&, i] {
        auto& ring = rings[static_cast<std::size_t>(i)];
        auto& mine = latencies[static_cast<std::size_t>(i)];
        mine.reserve(20000);
        std::optional<std::uint64_t> last;
        while (!stop.load(std::memory_order_relaxed)) {
          const auto record = paced ? ring.next_paced(100ms) : ring.next(100ms);
          if (!record)
            continue;
          const std::int64_t now = mono_ns();
          if (recording.load(std::memory_order_relaxed)) {
            mine.push_back(static_cast<double>(now - record->t_mono_ns) * 1e-3);
            if (last && record->seq != *last + 1)
              lost[static_cast<std::size_t>(i)] += record->seq - *last - 1;
          }
          last = record->seq;
        }
      });
    }
    std::this_thread::sleep_for(3s);  // settle (the stalled readers never call next())
    recording = true;
    const double cpu0 = daemon.cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(10s);
    const double cpu = daemon.cpu_seconds() - cpu0;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    recording = false;
    stop = true;
    for (auto& t : threads)
      t.join();
    Percentiles all;
    std::uint64_t lost_total = 0;
    for (std::size_t i = 0; i < latencies.size(); ++i) {
      all.values.insert(all.values.end(), latencies[i].begin(), latencies[i].end());
      lost_total += lost[i] + rings[i].lost();
    }
    std::sort(all.values.begin(), all.values.end());
    state.counters["cpu_pct"] = 100.0 * cpu / wall;
    state.counters["p50_us"] = all.at(0.50);
    state.counters["p99_us"] = all.at(0.99);
    state.counters["max_us"] = all.values.empty() ? 0.0 : all.values.back();
    state.counters["rss_mb"] = daemon.peak_rss_mb();
    state.counters["samples"] = static_cast<double>(all.values.size());
    state.counters["lost"] = static_cast<double>(lost_total);
  }
}

BENCHMARK(BM_RingFanout)
    ->ArgNames({"clients", "stalled", "paced"})
    ->Args({64, 0, 0})
    ->Args({64, 1, 0})
    ->Args({64, 0, 1})
    ->Args({64, 1, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

BENCHMARK(BM_Fanout)
    ->ArgNames({"clients", "stalled", "io_uring"})
    ->Args({64, 0, 1})
    ->Args({64, 1, 1})
    ->Args({64, 0, 0})  // the same with one sendmsg per client and sample
    ->Args({1, 0, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
