#include "gpsd_server.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <iterator>
#include <nlohmann/json.hpp>

#include "accelcal/error.hpp"
#include "backoff.hpp"

namespace accelcal::mqtt {

namespace {

constexpr std::size_t kMaxRequestBytes = 1024;  // gpsd's own limit on a client's request line
constexpr const char* kGpsdRelease = "3.22";    // the dialect spoken: gpsd 3.22, protocol 3.14
constexpr int kGpsdProtoMajor = 3;
constexpr int kGpsdProtoMinor = 14;

// An ERROR object; the message is JSON-escaped (it may quote what a client sent).
std::string error_line(const std::string& message) {
  return nlohmann::json{{"class", "ERROR"}, {"message", message}}.dump(
             -1, ' ', false, nlohmann::json::error_handler_t::replace) +
         "\r\n";
}

}  // namespace

std::string gpsd_time(double unix_s) {
  const double whole = std::floor(unix_s);
  auto ms = static_cast<int>(std::lround((unix_s - whole) * 1000.0));
  auto seconds = static_cast<std::time_t>(whole);
  if (ms >= 1000) {
    ms -= 1000;
    ++seconds;
  }
  std::tm tm{};
  ::gmtime_r(&seconds, &tm);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", tm.tm_year + 1900, tm.tm_mon + 1,
                     tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
}

std::string att_line(const protocol::Sample& s, const std::string& device) {
  const auto& a = s.acc_mps2;
  std::string line;
  line.reserve(192);
  fmt::format_to(std::back_inserter(line),
                 "{{\"class\":\"ATT\",\"device\":\"{}\",\"time\":\"{}\",\"acc_len\":{:.6f},"
                 "\"acc_x\":{:.6f},\"acc_y\":{:.6f},\"acc_z\":{:.6f}",
                 device, gpsd_time(s.time_unix_s),
                 std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), a[0], a[1], a[2]);
  if (s.temp_c)
    fmt::format_to(std::back_inserter(line), ",\"temp\":{:.2f}", *s.temp_c);
  line += "}\r\n";
  return line;
}

GpsdServer::GpsdServer(const GpsdConfig& config, std::string device)
    : config_(config),
      device_(std::move(device)),
      activated_(gpsd_time(
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count())) {
  const std::string where = fmt::format("gpsd listener {}:{}", config_.address, config_.port);
  const bool v6 = config_.address.find(':') != std::string::npos;
  listener_.reset(::socket(v6 ? AF_INET6 : AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!listener_)
    throw SystemError(where, "cannot create socket", errno);
  const int one = 1;
  ::setsockopt(listener_.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_storage storage{};
  socklen_t length = 0;
  const std::string address = config_.address == "localhost" ? "127.0.0.1" : config_.address;
  if (v6) {
    auto* a6 = reinterpret_cast<sockaddr_in6*>(&storage);
    a6->sin6_family = AF_INET6;
    a6->sin6_port = htons(static_cast<std::uint16_t>(config_.port));
    if (::inet_pton(AF_INET6, address.c_str(), &a6->sin6_addr) != 1)
      throw Error(where, "not an IPv6 address");
    length = sizeof *a6;
  } else {
    auto* a4 = reinterpret_cast<sockaddr_in*>(&storage);
    a4->sin_family = AF_INET;
    a4->sin_port = htons(static_cast<std::uint16_t>(config_.port));
    if (::inet_pton(AF_INET, address.c_str(), &a4->sin_addr) != 1)
      throw Error(where, "not an IPv4 address");
    length = sizeof *a4;
  }
  if (::bind(listener_.get(), reinterpret_cast<sockaddr*>(&storage), length) != 0)
    throw SystemError(where, "cannot bind", errno);
  if (::listen(listener_.get(), 16) != 0)
    throw SystemError(where, "cannot listen", errno);
  length = sizeof storage;
  ::getsockname(listener_.get(), reinterpret_cast<sockaddr*>(&storage), &length);
  port_ = ntohs(v6 ? reinterpret_cast<sockaddr_in6*>(&storage)->sin6_port
                   : reinterpret_cast<sockaddr_in*>(&storage)->sin_port);
  spdlog::info("gpsd listener on {}:{} (device \"{}\")", config_.address, port_, device_);
}

void GpsdServer::collect(std::vector<pollfd>& fds) const {
  fds.push_back({listener_.get(), POLLIN, 0});
  for (const auto& c : clients_)
    fds.push_back({c.fd.get(), static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
}

void GpsdServer::handle(const pollfd* fds, std::size_t count) {
  if (count == 0)
    return;
  // Clients first (the slice matches clients_ as collect() saw it), then new ones.
  for (std::size_t i = 1; i < count && i - 1 < clients_.size(); ++i) {
    Client& c = clients_[i - 1];
    if (fds[i].revents & (POLLIN | POLLHUP | POLLERR))
      read_from(c);
    if (!c.closing || !c.out.empty())
      if (fds[i].revents & POLLOUT)
        write_to(c);
  }
  std::erase_if(clients_, [](const Client& c) { return !c.fd || (c.closing && c.out.empty()); });
  if (fds[0].revents & POLLIN)
    accept_clients();
}

void GpsdServer::accept_clients() {
  for (int i = 0; i < 16; ++i) {
    UniqueFd fd(::accept4(listener_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd)
      return;
    if (clients_.size() >= static_cast<std::size_t>(config_.max_clients)) {
      const std::string refusal = error_line("too many clients");
      [[maybe_unused]] auto n = ::send(fd.get(), refusal.data(), refusal.size(), MSG_NOSIGNAL);
      spdlog::warn("gpsd listener: refused a client (max_clients {})", config_.max_clients);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    Client& c = clients_.emplace_back();
    c.fd = std::move(fd);
    queue(c, version_line(), false);
    write_to(c);
  }
}

void GpsdServer::read_from(Client& c) {
  char chunk[2048];
  const ssize_t n = ::recv(c.fd.get(), chunk, sizeof chunk, 0);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
    c.fd.reset();
    return;
  }
  if (n < 0)
    return;
  c.in.append(chunk, static_cast<std::size_t>(n));
  for (auto newline = c.in.find('\n'); newline != std::string::npos; newline = c.in.find('\n')) {
    std::string line = c.in.substr(0, newline);
    c.in.erase(0, newline + 1);
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    if (!line.empty())
      request(c, line);
  }
  if (c.in.size() > kMaxRequestBytes) {
    queue(c, error_line("request too long"), false);
    c.in.clear();
    c.closing = true;
  }
}

void GpsdServer::request(Client& c, const std::string& text) {
  // gpsd requests: ?NAME; or ?NAME={json};  (several may share a line; one is enough here)
  std::string line = text;
  while (!line.empty() && line.back() == ';')
    line.pop_back();
  if (line.empty() || line.front() != '?') {
    queue(c, error_line("Unrecognized request '" + text.substr(0, 60) + "'"), false);
    return;
  }
  const auto equals = line.find('=');
  const std::string name =
      line.substr(1, equals == std::string::npos ? std::string::npos : equals - 1);
  nlohmann::json args = nlohmann::json::object();
  if (equals != std::string::npos) {
    args = nlohmann::json::parse(line.substr(equals + 1), nullptr, false);
    if (args.is_discarded() || !args.is_object()) {
      queue(c, error_line("Invalid " + name + ": bad JSON"), false);
      return;
    }
  }
  if (name == "WATCH") {
    if (auto e = args.find("enable"); e != args.end() && e->is_boolean()) {
      c.watching = e->get<bool>();
      // gpsd answers an enabling WATCH with the device list first.
      if (c.watching)
        queue(c, devices_line(), false);
    }
    queue(c, watch_line(c), false);
  } else if (name == "VERSION") {
    queue(c, version_line(), false);
  } else if (name == "DEVICES") {
    queue(c, devices_line(), false);
  } else if (name == "POLL") {
    queue(
        c,
        fmt::format("{{\"class\":\"POLL\",\"time\":\"{}\",\"active\":1,\"tpv\":[],\"sky\":[]}}\r\n",
                    gpsd_time(std::chrono::duration<double>(
                                  std::chrono::system_clock::now().time_since_epoch())
                                  .count())),
        false);
  } else {
    queue(c, error_line("Unrecognized request '" + name.substr(0, 60) + "'"), false);
  }
}

std::string GpsdServer::version_line() const {
  return fmt::format(
      "{{\"class\":\"VERSION\",\"release\":\"{}\",\"rev\":\"accelcal-mqtt\",\"proto_major\":{},"
      "\"proto_minor\":{}}}\r\n",
      kGpsdRelease, kGpsdProtoMajor, kGpsdProtoMinor);
}

std::string GpsdServer::devices_line() const {
  return fmt::format(
      "{{\"class\":\"DEVICES\",\"devices\":[{{\"class\":\"DEVICE\",\"path\":\"{}\","
      "\"driver\":\"accelcald\",\"activated\":\"{}\",\"native\":0}}]}}\r\n",
      device_, activated_);
}

std::string GpsdServer::watch_line(const Client& c) const {
  return fmt::format(
      "{{\"class\":\"WATCH\",\"enable\":{},\"json\":{},\"nmea\":false,\"raw\":0,"
      "\"scaled\":false,\"timing\":false,\"split24\":false,\"pps\":false}}\r\n",
      c.watching, c.watching);
}

void GpsdServer::queue(Client& c, const std::string& line, bool droppable) {
  if (droppable && c.out.size() + line.size() > config_.max_buffer_bytes) {
    ++dropped_;
    return;
  }
  c.out += line;
}

void GpsdServer::write_to(Client& c) {
  while (c.fd && !c.out.empty()) {
    const ssize_t n = ::send(c.fd.get(), c.out.data(), c.out.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      if (errno != EAGAIN)
        c.fd.reset();
      return;
    }
    c.out.erase(0, static_cast<std::size_t>(n));
  }
}

void GpsdServer::publish(const protocol::Sample& sample) {
  if (clients_.empty())
    return;
  if (config_.rate_hz > 0.0) {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_att_)
      return;
    next_att_ =
        std::max(next_att_ + seconds(1.0 / config_.rate_hz), now - seconds(1.0 / config_.rate_hz));
  }
  std::string line;
  for (auto& c : clients_) {
    if (!c.watching || !c.fd)
      continue;
    if (line.empty())
      line = att_line(sample, device_);
    queue(c, line, true);
    write_to(c);
  }
}

}  // namespace accelcal::mqtt
