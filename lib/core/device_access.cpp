#include "accelcal/device_access.hpp"

#include <grp.h>
#include <sys/stat.h>

#include <cerrno>
#include <string>

namespace accelcal {

std::string device_group(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return "";
  const group* g = ::getgrgid(st.st_gid);
  return g ? g->gr_name : std::to_string(st.st_gid);
}

std::string explain_device_refusal(int errnum, const std::string& path,
                                   std::string_view device_class) {
  const std::string cls(device_class);
  if (errnum == EPERM) {
    return "the device policy refused " + path +
           " (EPERM: not file permissions; under systemd the unit's DevicePolicy=/DeviceAllow=). "
           "accelcald.service allows 'DeviceAllow=" +
           cls +
           " rw'; if a drop-in narrowed it, "
           "`sudo systemctl edit accelcald.service` and set [Service] DeviceAllow=" +
           cls +
           " rw, then `sudo systemctl restart accelcald` (docs/deployment.md, \"Another I2C bus "
           "or GPIO chip\"); `systemctl show -p DeviceAllow accelcald` shows what applies";
  }
  const std::string group = device_group(path);
  const std::string owner = group.empty() ? "its group" : "group '" + group + "'";
  return "permission denied on " + path + " (EACCES: file permissions, owned by " + owner +
         "): add the user to it (`sudo usermod -aG " + (group.empty() ? "<group>" : group) +
         " <user>`, then log in again; the package's accelcal user is in i2c and gpio) or "
         "fix the udev rule (60-accelcal.rules)";
}

}  // namespace accelcal
