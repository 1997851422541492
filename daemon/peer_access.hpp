// Who is on the other end of a client socket and whether that peer may change the calibration:
// root, the daemon's own user, or a process that has the configured group as its primary or one
// of its supplementary groups. Decided from the peer's own credentials as the kernel gives them
// for the socket (SO_PEERCRED: uid and gid; SO_PEERGROUPS: the supplementary groups), i.e. the
// process' groups when it connected, not the account database: a user added to the group in
// /etc/group must log in again (as for file permissions), and a process that dropped the group
// (setgroups) is not a member.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace accelcal::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  // supplementary (SO_PEERGROUPS; empty on a kernel before 4.13)
};

// Throws accelcal::SystemError if the kernel does not say (SO_PEERCRED).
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
