#include "daemon/peer_access.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <vector>

#include "accelcal/error.hpp"

namespace accelcal::daemon {

PeerCredentials peer_credentials(int socket_fd) {
  ucred cred{};
  socklen_t length = sizeof cred;
  if (::getsockopt(socket_fd, SOL_SOCKET, SO_PEERCRED, &cred, &length) != 0)
    throw SystemError("client socket", "SO_PEERCRED failed", errno);
  PeerCredentials peer{cred.pid, cred.uid, cred.gid, {}};
  peer.groups.resize(64);
  for (int attempt = 0; attempt < 2; ++attempt) {
    socklen_t bytes = static_cast<socklen_t>(peer.groups.size() * sizeof(gid_t));
    if (::getsockopt(socket_fd, SOL_SOCKET, SO_PEERGROUPS, peer.groups.data(), &bytes) == 0) {
      peer.groups.resize(bytes / sizeof(gid_t));
      return peer;
    }
    if (errno != ERANGE)
      break;
    peer.groups.resize(bytes / sizeof(gid_t) + 1);  // the kernel said how many
  }
  peer.groups.clear();  // no SO_PEERGROUPS: only the primary group counts
  return peer;
}

PeerPolicy::PeerPolicy(const std::string& group) : group_(group), own_uid_(::geteuid()) {
  if (group.empty())
    return;
  std::vector<char> buffer(16384);
  struct group g {};
  struct group* found = nullptr;
  const int err = ::getgrnam_r(group.c_str(), &g, buffer.data(), buffer.size(), &found);
  if (err != 0 || found == nullptr)
    throw Error("[socket] group", "no group named \"" + group + "\" on this system");
  gid_ = found->gr_gid;
}

bool PeerPolicy::allows_control(const PeerCredentials& peer) const {
  if (peer.uid == 0 || peer.uid == own_uid_)
    return true;
  if (!gid_)
    return false;
  return peer.gid == *gid_ ||
         std::find(peer.groups.begin(), peer.groups.end(), *gid_) != peer.groups.end();
}

}  // namespace accelcal::daemon
