// Turning a report document (report_document.hpp) into the HTML file: runs the renderer,
// tools/report/render_report.py (python3 and matplotlib, an optional part of the install), and
// writes its output atomically, so a failed render leaves no partial file behind.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace accelcal::report {

// The renderer script: $ACCELCAL_REPORT_RENDERER, else the installed one
// (<datadir>/accelcal/report/render_report.py), else this source tree's. Throws
// accelcal::Error naming where it looked when none exists.
std::filesystem::path renderer_path();

// Throws accelcal::Error naming the path when `output` cannot be written (its directory is
// missing or not writable, or it is a directory): checked before any work is done.
void check_output_path(const std::filesystem::path& output);

// Renders `document` and replaces `output` atomically with the HTML. Throws accelcal::Error
// with the renderer's own message (e.g. matplotlib missing) when it fails; `output` is then
// untouched.
void write_report(const nlohmann::ordered_json& document, const std::filesystem::path& output);

}  // namespace accelcal::report
