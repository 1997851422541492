#include "accelcal/error.hpp"

#include <cstring>
#include <utility>

namespace accelcal {

namespace {
std::string join(const std::string& where, const std::string& what) {
  return where.empty() ? what : where + ": " + what;
}
}  // namespace

Error::Error(std::string where, const std::string& what)
    : std::runtime_error(join(where, what)), where_(std::move(where)) {}

Error::Error(const std::string& what) : std::runtime_error(what) {}

SystemError::SystemError(std::string where, const std::string& what, int errnum)
    : Error(std::move(where), what + " (" + std::strerror(errnum) + ")"), errnum_(errnum) {}

}  // namespace accelcal
