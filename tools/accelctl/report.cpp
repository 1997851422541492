// accelctl report: the report of the daemon's stored calibration (docs/report.md), built from
// its CALIBRATION reply (the calibration with its kept holds) exactly as `accelcal report`
// builds it from a file.
#include <fmt/format.h>

#include <iostream>
#include <limits>

#include "accelcal/error.hpp"
#include "commands.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_json.hpp"
#include "protocol/codec.hpp"
#include "protocol/command.hpp"
#include "protocol/connection.hpp"
#include "report/report_document.hpp"
#include "report/report_renderer.hpp"

namespace accelcal::accelctl {

int cmd_report(const Common& c, const std::string& output, const std::string& document) {
  if (output.empty() && document.empty())
    throw Error("accelctl report", "name the HTML file to write (-o report.html)");
  if (!output.empty())
    report::check_output_path(output);
  const protocol::CalibrationInfo info = fetch_calibration(c);
  if (info.calibration.is_null())
    throw Error("accelcald", "no calibration stored: nothing to report");
  report::ReportInputs in;
  in.calibration_source = info.path ? *info.path : "accelcald (" + c.socket_path + ")";
  in.calibration = io::calibration_from_json(info.calibration, in.calibration_source);
  in.calibration_json = info.calibration;
  // The calibrations the daemon keeps in its history: the report's "Stored calibrations".
  for (const protocol::HistoryItem& e : fetch_history(c).entries) {
    if (e.error) {
      std::cerr << fmt::format("accelctl: history entry {} left out of the report: {}\n", e.number,
                               *e.error);
      continue;
    }
    CalibrationSummary s;
    s.created_utc = e.created_utc.value_or("");
    s.predicted_rms_error_mg =
        e.predicted_error_mg.value_or(std::numeric_limits<double>::infinity());
    s.residual_rms_mg = e.residual_rms_mg.value_or(std::numeric_limits<double>::infinity());
    s.orientations = static_cast<std::size_t>(e.orientations);
    s.temp_c = e.temp_c;
    in.history.push_back(s);
    in.history_sources.push_back(fmt::format("history {} ({})", e.number, e.path));
  }
  const nlohmann::ordered_json doc = report::build_report_document(in);
  if (!document.empty())
    io::write_file_atomically(document, doc.dump(1) + "\n");
  if (!output.empty()) {
    report::write_report(doc, output);
    std::cout << fmt::format("wrote {}: the report of {}\n", output, in.calibration_source);
  }
  return kExitOk;
}

}  // namespace accelcal::accelctl
