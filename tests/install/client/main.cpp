// Speaks the daemon's protocol over a socketpair with the installed accelcal::protocol: writes a
// SAMPLE line (as accelcald does) into one end, reads it with Connection on the other, and
// checks that what arrives is what was sent. Exit status 0 only if every field round-trips.
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <variant>

#include "accelcal/unique_fd.hpp"
#include "protocol/codec.hpp"
#include "protocol/connection.hpp"

namespace protocol = accelcal::protocol;

int main() {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    std::perror("socketpair");
    return 1;
  }
  accelcal::UniqueFd daemon_end(fds[0]);
  auto client = protocol::Connection::adopt(accelcal::UniqueFd(fds[1]), "socketpair");

  protocol::Sample sent;
  sent.seq = 42;
  sent.t_mono_ns = 123456789;
  sent.acc_mps2 = {0.5, -0.25, 9.80665};
  sent.calibrated = true;
  const std::string line = protocol::encode(sent);
  if (::write(daemon_end.get(), line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    std::perror("write");
    return 1;
  }
  const auto message = client.read(std::chrono::milliseconds(2000));
  const auto* got = message ? std::get_if<protocol::Sample>(&*message) : nullptr;
  if (!got) {
    std::fprintf(stderr, "client: no SAMPLE read back from %s", line.c_str());
    return 1;
  }
  if (got->seq != sent.seq || got->t_mono_ns != sent.t_mono_ns || got->acc_mps2 != sent.acc_mps2 ||
      !got->calibrated) {
    std::fprintf(stderr, "client: SAMPLE changed on the way: sent %s", line.c_str());
    return 1;
  }

  std::printf("client: SAMPLE seq %llu read back through accelcal::protocol\n",
              static_cast<unsigned long long>(got->seq));
  return 0;
}
