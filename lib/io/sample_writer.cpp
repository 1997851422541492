#include "io/sample_writer.hpp"

#include <array>
#include <charconv>
#include <cmath>

namespace accelcal::io {

namespace {
// Appends `value` in its shortest round-trip form.
char* put_number(char* p, char* end, double value) {
  return std::to_chars(p, end, value).ptr;
}

// Up to eight numbers of at most 24 characters each, separators and a newline.
constexpr std::size_t kLineCapacity = 8 * 26 + 2;

std::size_t format_into(std::array<char, kLineCapacity>& buf, const Sample& s,
                        bool with_temperature, double temp_c,
                        const Eigen::Vector3d* gyro = nullptr) {
  char* p = buf.data();
  char* const end = buf.data() + buf.size();
  p = put_number(p, end, s.t_s);
  for (int axis = 0; axis < 3; ++axis) {
    *p++ = ',';
    p = put_number(p, end, s.v[axis]);
  }
  if (gyro != nullptr) {
    for (int axis = 0; axis < 3; ++axis) {
      *p++ = ',';
      p = put_number(p, end, (*gyro)[axis]);
    }
  }
  if (with_temperature) {
    *p++ = ',';
    p = put_number(p, end, temp_c);
  }
  return static_cast<std::size_t>(p - buf.data());
}
}  // namespace

SampleWriter::SampleWriter(std::ostream& out, SampleWriterOptions options)
    : out_(out), options_(std::move(options)) {
  if (!options_.comment.empty())
    out_ << "# " << options_.comment << '\n';
  if (options_.units)
    out_ << "# units: " << to_string(*options_.units) << '\n';
  out_ << "t_s,ax,ay,az" << (options_.with_gyro ? ",gx,gy,gz" : "")
       << (options_.with_temperature ? ",temp_c" : "") << '\n';
}

void SampleWriter::write(const Sample& s) {
  static const Eigen::Vector3d kNoGyro = Eigen::Vector3d::Zero();
  write_line(s, options_.with_gyro ? &kNoGyro : nullptr);
}

void SampleWriter::write(const Sample& s, const Eigen::Vector3d& gyro) {
  write_line(s, options_.with_gyro ? &gyro : nullptr);
}

void SampleWriter::write_line(const Sample& s, const Eigen::Vector3d* gyro) {
  if (std::isfinite(s.temp_c))
    last_temp_c_ = s.temp_c;
  std::array<char, kLineCapacity> buf{};
  const std::size_t n = format_into(buf, s, options_.with_temperature, last_temp_c_, gyro);
  buf[n] = '\n';
  out_.write(buf.data(), static_cast<std::streamsize>(n + 1));
  ++written_;
}

std::string format_sample_line(const Sample& s, bool with_temperature) {
  std::array<char, kLineCapacity> buf{};
  const double temp = std::isfinite(s.temp_c) ? s.temp_c : 0.0;
  const std::size_t n = format_into(buf, s, with_temperature, temp);
  return std::string(buf.data(), n);
}

}  // namespace accelcal::io
