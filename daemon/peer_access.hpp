// Who is on the other end of a client socket (SO_PEERCRED) and whether that peer may change
// the calibration: root, the daemon's own user, or a member of the configured group.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>

namespace accelcal::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
};

// Throws accelcal::SystemError if the kernel does not say.
PeerCredentials peer_credentials(int socket_fd);

class PeerPolicy {
 public:
  // `group` empty: only root and the daemon's user. Throws accelcal::Error for an unknown group.
  explicit PeerPolicy(const std::string& group);
  bool allows_control(const PeerCredentials& peer) const;
  std::optional<gid_t> group_id() const { return gid_; }
  const std::string& group_name() const { return group_; }

 private:
  std::string group_;
  std::optional<gid_t> gid_;
  uid_t own_uid_;
};

}  // namespace accelcal::daemon
