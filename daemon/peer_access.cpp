#include "daemon/peer_access.hpp"

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <vector>

#include "accelcal/error.hpp"

namespace accelcal::daemon {

PeerCredentials peer_credentials(int socket_fd) {
  ucred cred{};
  socklen_t length = sizeof cred;
  if (::getsockopt(socket_fd, SOL_SOCKET, SO_PEERCRED, &cred, &length) != 0)
    throw SystemError("client socket", "SO_PEERCRED failed", errno);
  return PeerCredentials{cred.pid, cred.uid, cred.gid};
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
  if (peer.gid == *gid_)
    return true;
  // Supplementary groups of the peer's user (the kernel only tells the primary one).
  std::vector<char> buffer(16384);
  passwd pw{};
  passwd* found = nullptr;
  if (::getpwuid_r(peer.uid, &pw, buffer.data(), buffer.size(), &found) != 0 || found == nullptr)
    return false;
  int count = 64;
  std::vector<gid_t> groups(static_cast<std::size_t>(count));
  if (::getgrouplist(found->pw_name, found->pw_gid, groups.data(), &count) < 0) {
    groups.resize(static_cast<std::size_t>(count));
    if (::getgrouplist(found->pw_name, found->pw_gid, groups.data(), &count) < 0)
      return false;
  }
  groups.resize(static_cast<std::size_t>(count));
  for (const gid_t g : groups) {
    if (g == *gid_)
      return true;
  }
  return false;
}

}  // namespace accelcal::daemon
