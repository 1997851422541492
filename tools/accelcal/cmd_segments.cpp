// accelcal segments: the still holds the detector finds in a recording and the distinct
// orientations they form, as a table or JSON (for scripts and the xsens end-to-end test).
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cmd_pipeline.hpp"
#include "command.hpp"

namespace accelcal::tool {
namespace {

struct SegmentsArgs {
  std::string input;
  std::string units;
  bool json = false;
  double max_angle_deg = 1.0;
  double min_hold_s = 1.0;
};

nlohmann::ordered_json vec_json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

void print_json(const Input& in, const Detection& d) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["source"] = in.file.source;
  j["units"] = to_string(in.units);
  j["samples"] = in.file.samples.size();
  j["noise_rms"] = d.noise_rms;
  ordered_json segs = ordered_json::array();
  for (std::size_t i = 0; i < d.segments.size(); ++i) {
    const Segment& s = d.segments[i];
    ordered_json o;
    o["start_t_s"] = s.start_t_s;
    o["end_t_s"] = s.end_t_s;
    o["first_line"] = in.file.lines[static_cast<std::size_t>(s.first_index)];
    o["samples"] = s.count;
    o["mean"] = vec_json(s.mean);
    o["variance"] = vec_json(s.variance);
    if (std::isfinite(s.temp_c))
      o["temp_c"] = s.temp_c;
    o["orientation"] = d.orientation_of_segment[i];
    segs.push_back(std::move(o));
  }
  j["segments"] = std::move(segs);
  ordered_json ors = ordered_json::array();
  for (std::size_t i = 0; i < d.set.size(); ++i) {
    const Orientation& o = d.set.orientations()[i];
    ors.push_back({{"direction", vec_json(d.set.direction(i))},
                   {"mean", vec_json(o.mean)},
                   {"variance", vec_json(o.variance)},
                   {"samples", o.samples},
                   {"segments", o.segments}});
  }
  j["orientations"] = std::move(ors);
  j["distinct_within_10_deg"] = d.distinct;
  if (const auto centre = d.set.centre())
    j["centre"] = vec_json(*centre);
  const auto& c = d.counters;
  j["counters"] = {{"blocks", c.blocks},
                   {"segments", c.segments},
                   {"dropped_short", c.dropped_short},
                   {"dropped_noisy", c.dropped_noisy},
                   {"gaps", c.gaps}};
  std::cout << j.dump(2) << '\n';
}

void print_table(const Input& in, const Detection& d, double max_angle_deg) {
  std::cout << fmt::format("{}: {} samples, units {}, noise {:.3g} rms per axis\n", in.file.source,
                           in.file.samples.size(), to_string(in.units), d.noise_rms);
  std::cout << fmt::format("{} segments:\n", d.segments.size());
  std::cout << "   #   start s    end s  samples   line  orient  mean\n";
  for (std::size_t i = 0; i < d.segments.size(); ++i) {
    const Segment& s = d.segments[i];
    std::cout << fmt::format("  {:2}  {:8.2f} {:8.2f}  {:7}  {:5}  {:6}  {}\n", i + 1, s.start_t_s,
                             s.end_t_s, s.count,
                             in.file.lines[static_cast<std::size_t>(s.first_index)],
                             d.orientation_of_segment[i] + 1, format_vector(s.mean));
  }
  std::cout << fmt::format("{} orientations (holds within {} deg merged; {} within 10 deg):\n",
                           d.set.size(), max_angle_deg, d.distinct);
  std::cout << "   #  direction                 holds  samples  mean\n";
  for (std::size_t i = 0; i < d.set.size(); ++i) {
    const Orientation& o = d.set.orientations()[i];
    std::cout << fmt::format("  {:2}  {}  {:5}  {:7}  {}\n", i + 1,
                             format_direction(d.set.direction(i)), o.segments, o.samples,
                             format_vector(o.mean));
  }
}

int run_segments(const SegmentsArgs& a) {
  const Input in = read_input(a.input, a.units);
  DetectionOptions opt;
  opt.max_angle_deg = a.max_angle_deg;
  opt.detector.min_hold_s = a.min_hold_s;
  const Detection d = detect(in, opt);
  if (a.json)
    print_json(in, d);
  else
    print_table(in, d, a.max_angle_deg);
  return kExitOk;
}

const bool registered = register_command({
    "segments",
    "List the still holds and distinct orientations found in a recording",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<SegmentsArgs>();
      sub.add_option("FILE", a->input, "samples, or - for stdin")->required();
      sub.add_option("--units", a->units, "g, mps2, counts or raw (default: file comment/guess)");
      sub.add_flag("--json", a->json, "JSON instead of a table");
      sub.add_option("--max-angle", a->max_angle_deg, "degrees within which holds merge (1)");
      sub.add_option("--min-hold", a->min_hold_s, "shortest hold kept, s (default 1)");
      return [a] { return run_reporting_bad_input([&] { return run_segments(*a); }); };
    },
});

}  // namespace
}  // namespace accelcal::tool
