// The orientation set: static segments whose gravity directions agree within an angle are
// revisits of one orientation and are merged (sample-weighted mean, pooled variance); the set
// counts the distinct ones and lets the solver reject one with a reason. Design: docs/detector.md.
//
// Directions are taken relative to a centre (the zero-g reading): zero for g, m/s^2 and
// two's-complement counts; for raw units with an unknown offset (offset-binary counts, the xsens
// file) the direction of `mean` itself means nothing, so the set either uses a centre the caller
// gives (e.g. 32768 for MPU6050 offset-binary, or the solver's current bias b) or estimates one
// from the segments (kAuto): the per-axis midrange of the segment means, replaced by an algebraic
// sphere fit as soon as four or more segments make it well posed. Whenever the centre moves by
// more than 1 % of the radius the segments are clustered again from scratch (they are all kept),
// so an early rough centre never leaves a lasting mistake.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "accelcal/orientation.hpp"
#include "accelcal/segment.hpp"

namespace accelcal::calib {

enum class CentreMode {
  kZero,   // readings are centred on zero (g, m/s^2, counts)
  kGiven,  // OrientationSetOptions::centre
  kAuto,   // estimated from the segments (raw units)
};

struct OrientationSetOptions {
  double max_angle_deg = 10.0;  // segments closer than this are one orientation
  CentreMode centre_mode = CentreMode::kZero;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // used with kGiven
};

class OrientationSet {
 public:
  // Throws accelcal::Error for an angle outside (0, 90] degrees or a non-finite centre.
  explicit OrientationSet(OrientationSetOptions options = {});

  // Adds a segment; returns true if it opened a new distinct orientation (after any
  // re-clustering, i.e. the number of distinct orientations grew). Segments with no samples or
  // non-finite means are ignored (returns false).
  bool add(const Segment& segment);
  // Index (into orientations()) of the orientation the latest added segment belongs to.
  std::size_t last_index() const { return last_index_; }

  // Distinct orientations, in order of first appearance.
  const std::vector<Orientation>& orientations() const { return orientations_; }
  std::size_t size() const { return orientations_.size(); }
  // The ones not rejected (what the solver should use), and how many there are.
  std::vector<Orientation> accepted() const;
  std::size_t accepted_count() const;
  // Indices (into orientations()) of the accepted ones, in the order accepted() gives them.
  std::vector<std::size_t> accepted_indices() const;

  // The solver rejects an orientation (bad residual, saturated...). The mark sits on its
  // segments, so it survives re-clustering; a later segment revisiting the orientation is not
  // rejected, and the orientation counts as rejected only while all its segments are.
  void reject(std::size_t index, const std::string& reason);
  void clear_rejections();
  bool rejected(std::size_t index) const;
  std::string reject_reason(std::size_t index) const;  // empty unless rejected

  // Changes the centre (kGiven) and re-clusters every segment.
  void set_centre(const Eigen::Vector3d& centre);
  // The centre in use (kAuto: the latest estimate; nullopt before the first segment).
  std::optional<Eigen::Vector3d> centre() const;
  // Unit gravity direction of an orientation relative to the centre.
  Eigen::Vector3d direction(std::size_t index) const;

  // Every segment added (and kept: empty or non-finite ones are not), in order, and the
  // orientation each belongs to now (re-clustering may renumber orientations).
  const std::vector<Segment>& segments() const { return segments_; }
  std::size_t orientation_of(std::size_t segment_index) const {
    return marks_.at(segment_index).orientation;
  }
  void clear();

 private:
  struct Mark {
    std::size_t orientation = 0;
    bool rejected = false;
    std::string reason;
  };
  void recluster();
  void assign(std::size_t segment_index);
  std::optional<Eigen::Vector3d> estimate_centre() const;
  bool update_auto_centre();  // true if it re-clustered

  OrientationSetOptions options_;
  double cos_max_angle_ = 0.0;
  std::optional<Eigen::Vector3d> centre_;
  double radius_ = 0.0;  // typical |mean - centre|, for the "centre moved" test
  std::vector<Segment> segments_;
  std::vector<Mark> marks_;
  std::vector<Orientation> orientations_;
  std::size_t last_index_ = 0;
};

}  // namespace accelcal::calib
