// Why a device node (/dev/i2c-N, /dev/gpiochipN) could not be opened, told apart by errno,
// because the two refusals need different fixes:
// - EPERM: a device policy refused it (systemd's DevicePolicy=/DeviceAllow= in the service's
//   cgroup, or a container's device rules); file permissions are not the cause.
// - EACCES: file permissions: the user is not in the group that owns the node.
#pragma once

#include <string>
#include <string_view>

namespace accelcal {

// The group owning `path` ("i2c"), or its number, or "" if `path` cannot be stat'ed.
std::string device_group(const std::string& path);

// The message for a refused open of `path` (errnum EPERM or EACCES), naming the fix:
// for EPERM the unit's DeviceAllow= with `device_class` ("char-i2c", "char-gpiochip") and the
// drop-in command, for EACCES the owning group and the udev rule.
std::string explain_device_refusal(int errnum, const std::string& path,
                                   std::string_view device_class);

}  // namespace accelcal
