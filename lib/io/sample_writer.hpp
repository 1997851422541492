// Writes samples as the CSV that sample_reader.hpp reads: a `# units:` comment when the units
// are known, a header line `t_s,ax,ay,az[,gx,gy,gz][,temp_c]`, then one line per sample with every
// number in its shortest exact form (std::to_chars), so reading back gives the same doubles.
// `accelcal simulate`, `accelcal apply` and `accelctl record` all write this format.
#pragma once

#include <optional>
#include <ostream>
#include <string>

#include "accelcal/calibration.hpp"
#include "accelcal/sample.hpp"

namespace accelcal::io {

struct SampleWriterOptions {
  bool with_temperature = false;    // a last column temp_c
  bool with_gyro = false;           // columns gx gy gz after az
  std::optional<InputUnits> units;  // written as `# units: NAME`
  std::string comment;              // optional first comment line (no newlines)
};

class SampleWriter {
 public:
  // Writes the comments and the header line at once.
  SampleWriter(std::ostream& out, SampleWriterOptions options);

  // One line. With a temperature column, a NaN temperature is written as the last finite one
  // (or 0 before any), since the reader rejects non-finite fields.
  void write(const Sample& s);
  // One line with the gyro columns (with_gyro; write(s) alone writes zeros there); `gyro` is
  // ignored without them.
  void write(const Sample& s, const Eigen::Vector3d& gyro);
  void flush() { out_.flush(); }
  std::size_t written() const { return written_; }

 private:
  void write_line(const Sample& s, const Eigen::Vector3d* gyro);

  std::ostream& out_;
  SampleWriterOptions options_;
  double last_temp_c_ = 0.0;
  std::size_t written_ = 0;
};

// The data line for one sample, without the newline ("0.01,0.001,-0.002,1.0003").
std::string format_sample_line(const Sample& s, bool with_temperature);

}  // namespace accelcal::io
