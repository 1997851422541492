// A gpsd-dialect listener for existing local tools (gpspipe -w, python3-gps, anything built on
// libgps): loopback TCP, VERSION on connect, ?WATCH/?VERSION/?DEVICES/?POLL requests, and
// accelcald's calibrated samples as ATT objects (acc_x/acc_y/acc_z in m/s^2, acc_len, temp),
// CRLF line ends, as gpsd 3.22 sends them. Each client has a bounded output buffer: a client
// that reads too slowly loses ATT lines (counted), never blocks the bridge.
#pragma once

#include <poll.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "accelcal/unique_fd.hpp"
#include "bridge_config.hpp"
#include "protocol/messages.hpp"

namespace accelcal::mqtt {

// One ATT object line (with "\r\n") for a sample, as gpsd 3.22 writes them.
std::string att_line(const protocol::Sample& sample, const std::string& device);
// "2026-12-17T12:00:00.123Z" (gpsd's ISO 8601 with milliseconds).
std::string gpsd_time(double unix_s);

class GpsdServer {
 public:
  // Binds and listens (throws accelcal::SystemError naming address:port).
  GpsdServer(const GpsdConfig& config, std::string device);

  int port() const { return port_; }  // the bound port (config port 0: the one chosen)
  std::size_t clients() const { return clients_.size(); }
  std::uint64_t lines_dropped() const { return dropped_; }

  // Poll loop integration: appends the listening socket and every client; handle() takes the
  // same slice back after poll.
  void collect(std::vector<pollfd>& fds) const;
  void handle(const pollfd* fds, std::size_t count);

  void publish(const protocol::Sample& sample);

 private:
  struct Client {
    UniqueFd fd;
    std::string in;
    std::string out;
    bool watching = false;
    bool closing = false;  // flush `out`, then close
  };

  void accept_clients();
  void read_from(Client& c);
  void request(Client& c, const std::string& line);
  void write_to(Client& c);
  void queue(Client& c, const std::string& line, bool droppable);
  std::string version_line() const;
  std::string devices_line() const;
  std::string watch_line(const Client& c) const;

  GpsdConfig config_;
  std::string device_;
  std::string activated_;
  UniqueFd listener_;
  int port_ = 0;
  std::vector<Client> clients_;
  std::uint64_t dropped_ = 0;
  std::chrono::steady_clock::time_point next_att_{};
};

}  // namespace accelcal::mqtt
