#include "io/hold_store.hpp"

#include <cstdio>

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <nlohmann/json.hpp>

#include "accelcal/error.hpp"
#include "io/atomic_file.hpp"
#include "io/format_error.hpp"
#include "io/input_limits.hpp"
#include "io/json_fields.hpp"
#include "io/utc_time.hpp"
#include "io/whole_file.hpp"

namespace accelcal::io {

namespace fs = std::filesystem;
using json = nlohmann::json;
using json_fields::Place;

namespace {

constexpr const char* kFormat = "accelcal-holds";
constexpr double kMinTempC = -40.0;  // the MPU6050's operating range, as calibration files
constexpr double kMaxTempC = 85.0;
constexpr long long kMaxSamples = 1LL << 40;

json vector_json(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

KeptHold read_hold(const json& j, const Place& place) {
  json_fields::expect_object(j, place);
  KeptHold k;
  Orientation& o = k.hold;
  o.mean = json_fields::vector3(json_fields::require(j, "mean", place), place.key("mean"));
  o.variance =
      json_fields::vector3(json_fields::require(j, "variance", place), place.key("variance"));
  for (int axis = 0; axis < 3; ++axis) {
    if (o.variance[axis] < 0.0)
      place.key("variance").index(static_cast<std::size_t>(axis)).fail("cannot be negative");
  }
  o.samples = static_cast<std::size_t>(json_fields::integer(
      json_fields::require(j, "samples", place), place.key("samples"), 1, kMaxSamples));
  o.segments = 1;
  const Place tp = place.key("temp_c");
  const json& t = json_fields::require(j, "temp_c", place);
  o.temp_c = json_fields::finite_number(t, tp);
  if (o.temp_c < kMinTempC || o.temp_c > kMaxTempC)
    tp.fail("expected a temperature in [-40, 85] C (the MPU6050's operating range), got " +
            t.dump());
  k.time_utc =
      json_fields::string(json_fields::require(j, "time_utc", place), place.key("time_utc"));
  if (k.time_utc.empty())
    place.key("time_utc").fail("must not be empty");
  return k;
}

}  // namespace

std::string holds_to_text(const std::vector<KeptHold>& holds) {
  json list = json::array();
  for (std::size_t i = 0; i < holds.size(); ++i) {
    const Orientation& o = holds[i].hold;
    if (!o.mean.allFinite() || !o.variance.allFinite() || !std::isfinite(o.temp_c) ||
        o.samples == 0)
      throw Error(fmt::format("kept hold {}", i),
                  "has a non-finite mean, variance or temperature or no samples; not written");
    list.push_back({{"mean", vector_json(o.mean)},
                    {"variance", vector_json(o.variance)},
                    {"samples", o.samples},
                    {"temp_c", o.temp_c},
                    {"time_utc", holds[i].time_utc}});
  }
  const json doc = {{"format", kFormat},
                    {"version", HoldStore::kFormatVersion},
                    {"units", "g"},
                    {"max_holds", HoldStore::kMaxKeptHolds},
                    {"holds", std::move(list)}};
  return doc.dump(1) + "\n";
}

std::vector<KeptHold> holds_from_text(std::string_view text, const std::string& source) {
  const json j = json_fields::parse_document(text, source);
  const Place doc{&source, ""};
  json_fields::expect_object(j, doc);
  const std::string format =
      json_fields::string(json_fields::require(j, "format", doc), doc.key("format"));
  if (format != kFormat)
    doc.key("format").fail(fmt::format("expected \"{}\", got \"{}\"", kFormat, format));
  const long long version =
      json_fields::integer(json_fields::require(j, "version", doc), doc.key("version"), 0, 1 << 30);
  if (version != HoldStore::kFormatVersion)
    doc.key("version").fail(fmt::format("version {} is not supported (this reader knows {})",
                                        version, HoldStore::kFormatVersion));
  const std::string units =
      json_fields::string(json_fields::require(j, "units", doc), doc.key("units"));
  if (units != "g")
    doc.key("units").fail("expected \"g\", got \"" + units + "\"");
  const Place hp = doc.key("holds");
  const json& list = json_fields::require(j, "holds", doc);
  const std::size_t n = json_fields::array(list, hp);
  if (n > HoldStore::kMaxKeptHolds)
    hp.fail(fmt::format("{} holds, at most {} are kept", n, HoldStore::kMaxKeptHolds));
  std::vector<KeptHold> holds;
  holds.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    holds.push_back(read_hold(list[i], hp.index(i)));
  return holds;
}

HoldStore::HoldStore(fs::path directory) : directory_(std::move(directory)) {}

HoldLoadResult HoldStore::load() const {
  HoldLoadResult result;
  const fs::path file = path();
  std::error_code ec;
  if (fs::symlink_status(file, ec).type() == fs::file_type::not_found)
    return result;
  try {
    result.holds =
        holds_from_text(read_whole_file(file.string(), kMaxHoldFileBytes), file.string());
    return result;
  } catch (const SystemError& e) {
    result.error = std::string(e.what()) + " (left in place)";
    return result;
  } catch (const FormatError& e) {
    const fs::path aside = move_aside_as_bad(file, "kept holds");
    result.error = std::string(e.what()) + " (moved aside to " + aside.string() + ")";
    result.moved_aside_to = aside;
    return result;
  }
}

void HoldStore::save(std::vector<KeptHold> holds) const {
  if (holds.size() > kMaxKeptHolds)
    holds.erase(holds.begin(), holds.end() - static_cast<std::ptrdiff_t>(kMaxKeptHolds));
  write_file_atomically(path(), holds_to_text(holds));
}

}  // namespace accelcal::io
