// One error type for everything that can go wrong at set-up or on bad input: it carries what
// failed, where (file:line:col, bus/address/register, config key) and why, so every message
// a user sees names the place to look.
#pragma once

#include <stdexcept>
#include <string>

namespace accelcal {

class Error : public std::runtime_error {
 public:
  // `where` is the place ("cal.json: field 'bias'[2]", "/dev/i2c-1 0x68 reg 0x75"), `what` the
  // problem. The message is "where: what".
  Error(std::string where, const std::string& what);
  explicit Error(const std::string& what);

  const std::string& where() const noexcept { return where_; }

 private:
  std::string where_;
};

// An error from a system call: appends strerror(errnum) and keeps errno for callers that react
// to it (ENXIO means "nothing answers", EACCES "join a group", ...).
class SystemError : public Error {
 public:
  SystemError(std::string where, const std::string& what, int errnum);
  int errnum() const noexcept { return errnum_; }

 private:
  int errnum_;
};

}  // namespace accelcal
