// The numbers of a calibration report, as one JSON document ("accelcal-report", version 1) that
// tools/report/render_report.py turns into HTML: everything numeric is computed here, where the
// solver's uncertainty model lives (calib/stored_uncertainty.hpp); the renderer only draws.
// Fields: docs/report.md.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "accelcal/calibration.hpp"
#include "accelcal/calibration_summary.hpp"
#include "io/sample_reader.hpp"

namespace accelcal::report {

inline constexpr const char* kReportFormatName = "accelcal-report";

struct ReportInputs {
  Calibration calibration;
  std::string calibration_source;  // "cal.json", "accelcald (/run/accelcal/socket)"
  // The calibration's JSON as stored: sections the C++ types do not model yet pass through.
  nlohmann::json calibration_json;
  std::vector<io::SampleFile> recordings;  // sessions the calibration was solved from
  // Earlier stored calibrations, newest first: from their files (accelcal report --history) or
  // the daemon's HISTORY reply (accelctl report).
  std::vector<CalibrationSummary> history;
  std::vector<std::string> history_sources;
};

// Throws io::FormatError naming the file and field when the calibration has no orientations,
// or naming the recording when it is not in the calibration's units.
nlohmann::ordered_json build_report_document(const ReportInputs& in);

}  // namespace accelcal::report
