// docs/calibration-format.md must not drift from the code: its example must load, and every
// field the writer emits must appear in its table.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <set>
#include <string>

#include "common/files.hpp"
#include "common/temp_dir.hpp"
#include "io/calibration_json.hpp"
#include "sample_calibration.hpp"

namespace accelcal::io {
namespace {

const std::filesystem::path kDoc =
    std::filesystem::path(ACCELCAL_SOURCE_DIR) / "docs" / "calibration-format.md";

// The first ```json block after the heading `## Example`.
std::string documented_example() {
  const std::string md = test::slurp(kDoc);
  const auto heading = md.find("\n## Example");
  if (heading == std::string::npos)
    return "";
  const auto open = md.find("```json\n", heading);
  const auto close = md.find("\n```", open + 8);
  if (open == std::string::npos || close == std::string::npos)
    return "";
  return md.substr(open + 8, close - open - 8);
}

TEST(CalibrationFormatDoc, TheDocumentedExampleLoads) {
  ASSERT_TRUE(std::filesystem::exists(kDoc)) << kDoc;
  const std::string example = documented_example();
  ASSERT_FALSE(example.empty()) << "no ```json block under '## Example' in " << kDoc;
  const Calibration c = parse_calibration(example, kDoc.string());
  EXPECT_FALSE(c.orientations.empty());
  EXPECT_FALSE(c.parameter_names.empty());
  // Written back, the example is the same document (the doc shows what the code writes).
  EXPECT_EQ(nlohmann::json::parse(calibration_to_text(c)), nlohmann::json::parse(example));
}

TEST(CalibrationFormatDoc, EveryWrittenFieldIsInTheTable) {
  const std::string md = test::slurp(kDoc);
  const nlohmann::ordered_json j = calibration_to_json(testing::full_calibration());
  std::set<std::string> names;
  std::function<void(const nlohmann::ordered_json&, const std::string&)> walk =
      [&](const nlohmann::ordered_json& v, const std::string& prefix) {
        if (v.is_object()) {
          for (const auto& [key, child] : v.items()) {
            const std::string name = prefix.empty() ? key : prefix + "." + key;
            names.insert(name);
            walk(child, name);
          }
        } else if (v.is_array() && !v.empty() && v.front().is_object()) {
          walk(v.front(), prefix + "[]");
        }
      };
  walk(j, "");
  for (const auto& name : names)
    EXPECT_NE(md.find("| `" + name + "`"), std::string::npos) << name << " is not documented";
}

}  // namespace
}  // namespace accelcal::io
