// accelcal report: a calibration (and optionally the recordings it came from and earlier
// calibrations) in, one self-contained HTML report out (lib/report, tools/report).
#include <fmt/format.h>

#include <iostream>

#include "accelcal/json_text.hpp"
#include "cmd_pipeline.hpp"
#include "command.hpp"
#include "io/atomic_file.hpp"
#include "io/calibration_file.hpp"
#include "io/format_error.hpp"
#include "io/input_limits.hpp"
#include "io/whole_file.hpp"
#include "report/report_document.hpp"
#include "report/report_renderer.hpp"

namespace accelcal::tool {
namespace {

struct ReportArgs {
  std::string calibration;
  std::vector<std::string> recordings;
  std::vector<std::string> history;
  std::string output;
  std::string document;  // also write the report's numbers (JSON) here
};

int run_report(const ReportArgs& a) {
  if (a.output.empty() && a.document.empty())
    throw io::FormatError("-o", "", "name the HTML file to write (-o report.html)");
  if (!a.output.empty())
    report::check_output_path(a.output);  // before the work, so a typo costs nothing
  report::ReportInputs in;
  in.calibration = io::load_calibration(a.calibration);
  in.calibration_source = a.calibration;
  // Already validated by load_calibration; read again for the sections it does not model.
  in.calibration_json =
      parse_json_text(io::read_whole_file(a.calibration, io::kMaxCalibrationFileBytes));
  for (const std::string& path : a.recordings)
    in.recordings.push_back(io::read_samples(path));
  for (const std::string& path : a.history) {
    in.history.push_back(summarize(io::load_calibration(path)));
    in.history_sources.push_back(path);
  }
  const nlohmann::ordered_json doc = report::build_report_document(in);
  if (!a.document.empty())
    io::write_file_atomically(a.document, doc.dump(1) + "\n");
  if (!a.output.empty()) {
    report::write_report(doc, a.output);
    std::cerr << fmt::format("accelcal: wrote {} (open it in a browser; it prints on A4/Letter)\n",
                             a.output);
  }
  return kExitOk;
}

const bool registered = register_command({
    "report",
    "Write a calibration report: one self-contained HTML file with figures",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<ReportArgs>();
      sub.add_option("CAL", a->calibration, "the calibration JSON (accelcal solve, accelctl show)")
          ->required();
      sub.add_option("--recording", a->recordings,
                     "recording(s) the calibration was solved from: |a| and temperature over time")
          ->expected(1, -1);
      sub.add_option("--history", a->history,
                     "earlier calibrations of the same sensor (e.g. the daemon's history/*.json)")
          ->expected(1, -1);
      sub.add_option("-o,--output", a->output, "the HTML file to write (atomically)");
      sub.add_option("--json", a->document, "also write the report's numbers as JSON here");
      return [a] { return run_reporting_bad_input([&] { return run_report(*a); }); };
    },
});

}  // namespace
}  // namespace accelcal::tool
