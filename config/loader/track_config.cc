#include "config/loader/track_config.h"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/loader/quantity.h"
#include "models/common/units.h"

namespace brake_hil::config {
namespace {

using D = Dimension;

// Arc definition of the degree of curve: the angle subtended by a 100 ft arc.
constexpr double kDegreeOfCurveArcM = 100.0 * 12.0 * models::kMetersPerInch;

std::string Raw(const MapReader& r, const std::string& key) {
  const YAML::Node n = r.Node(key);
  return n.IsScalar() ? n.Scalar() : std::string("?");
}

// models::Track names the offending part at the start of its message: "track segment 3 (...)",
// "track gauge: ...", "track start: ...". Maps that to the file's key.
std::string ModelKey(const std::string& what) {
  const std::string seg = "track segment ";
  if (what.compare(0, seg.size(), seg) == 0) {
    std::size_t end = seg.size();
    while (end < what.size() && what[end] >= '0' && what[end] <= '9') ++end;
    if (end > seg.size()) return "segments[" + what.substr(seg.size(), end - seg.size()) + "]";
  }
  if (what.compare(0, 12, "track gauge:") == 0) return "gauge";
  if (what.compare(0, 12, "track start:") == 0) return "start";
  return "(model)";
}

models::TrackSegmentParams ReadSegment(const YAML::Node& node, const std::string& file,
                                       const std::string& path) {
  const std::vector<std::string> all = {"type",   "length",    "grade",         "radius",
                                        "degree", "direction", "superelevation"};
  // First pass only to learn the type (every key allowed), then a strict reader per type.
  const MapReader any(node, file, path, all);
  const std::string type = any.String("type");
  models::TrackSegmentParams s;
  if (type == "tangent" || type == "spiral") {
    const MapReader r(node, file, path, {"type", "length", "grade"});
    s.type =
        type == "tangent" ? models::TrackSegmentType::kTangent : models::TrackSegmentType::kSpiral;
    s.length_m = r.Quantity("length", D::kLength);
    if (!(s.length_m > 0.0)) r.Fail("length", "must be > 0 (got '" + Raw(r, "length") + "')");
    s.grade = r.Quantity("grade", D::kPercent);
    return s;
  }
  if (type != "curve")
    any.Fail("type", "must be one of tangent, spiral, curve (got '" + type + "')");
  const MapReader r(node, file, path, all);
  s.type = models::TrackSegmentType::kCurve;
  s.length_m = r.Quantity("length", D::kLength);
  if (!(s.length_m > 0.0)) r.Fail("length", "must be > 0 (got '" + Raw(r, "length") + "')");
  s.grade = r.Quantity("grade", D::kPercent);
  double radius_m = 0.0;
  if (r.Has("radius") == r.Has("degree"))
    r.Fail(r.Has("radius") ? "degree" : "radius", "a curve needs exactly one of radius, degree");
  if (r.Has("radius")) {
    radius_m = r.Quantity("radius", D::kLength);
    if (!(radius_m > 0.0)) r.Fail("radius", "must be > 0 (got '" + Raw(r, "radius") + "')");
  } else {
    const double degree_rad = r.Quantity("degree", D::kAngle);
    if (!(degree_rad > 0.0 && degree_rad < models::kPi))
      r.Fail("degree", "must be in (0, 180 deg) (got '" + Raw(r, "degree") + "')");
    radius_m = kDegreeOfCurveArcM / degree_rad;
  }
  const std::string direction = r.String("direction");
  const double e_m = r.Quantity("superelevation", D::kLength);
  if (!(e_m >= 0.0))
    r.Fail("superelevation", "must be >= 0 (got '" + Raw(r, "superelevation") +
                                 "'; the side follows from direction)");
  // A left-hand curve turns towards +psi and lifts its outer (right) rail: e < 0.
  if (direction == "left") {
    s.curvature_1pm = 1.0 / radius_m;
    s.superelevation_m = -e_m;
  } else if (direction == "right") {
    s.curvature_1pm = -1.0 / radius_m;
    s.superelevation_m = e_m;
  } else {
    r.Fail("direction", "must be 'left' or 'right' (got '" + direction + "')");
  }
  return s;
}

}  // namespace

models::TrackParams LoadTrack(const std::string& path) {
  const YAML::Node doc = LoadYamlFile(path);
  const MapReader root(doc, path, "", {"name", "description", "gauge", "start", "segments"});
  (void)root.String("name");                 // required; identifies the file in logs
  (void)root.OptionalString("description");  // checked to be a string; not kept
  models::TrackParams t;
  if (root.Has("gauge")) {
    t.gauge_m = root.Quantity("gauge", D::kLength);
    if (!(t.gauge_m > 0.0)) root.Fail("gauge", "must be > 0 (got '" + Raw(root, "gauge") + "')");
  }
  if (root.Has("start")) {
    const MapReader st = root.Map("start", {"s", "x", "y", "z", "heading"});
    if (st.Has("s")) t.s_begin_m = st.Quantity("s", D::kLength);
    if (st.Has("x")) t.origin_m.x() = st.Quantity("x", D::kLength);
    if (st.Has("y")) t.origin_m.y() = st.Quantity("y", D::kLength);
    if (st.Has("z")) t.origin_m.z() = st.Quantity("z", D::kLength);
    if (st.Has("heading")) t.heading_begin_rad = st.Quantity("heading", D::kAngle);
  }
  const YAML::Node segs = root.Node("segments");
  const std::string segs_path = root.KeyPath("segments");
  if (!segs.IsSequence() || segs.size() == 0)
    root.Fail("segments", "must be a non-empty list of {type, length, grade, ...}");
  for (std::size_t i = 0; i < segs.size(); ++i)
    t.segments.push_back(ReadSegment(segs[i], path, IndexPath(segs_path, i)));

  // Nothing the model would refuse leaves the loader.
  try {
    const models::Track track(t);
    (void)track;
  } catch (const std::invalid_argument& e) {
    throw ConfigError(path, ModelKey(e.what()), e.what());
  }
  return t;
}

}  // namespace brake_hil::config
