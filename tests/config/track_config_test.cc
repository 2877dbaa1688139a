#include "config/loader/track_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "models/common/units.h"
#include "models/train/track.h"
#include "tests/test_utilities/config_errors.h"

namespace brake_hil::config {
namespace {

using models::TrackSegmentType;

std::string SourceDir() {
  const char* s = std::getenv("BRAKE_HIL_SOURCE_DIR");
  return s != nullptr && *s != '\0' ? std::string(s) : std::string(".");
}
std::string Shipped(const std::string& name) { return SourceDir() + "/config/tracks/" + name; }
std::string Bad(const std::string& name) { return SourceDir() + "/tests/config/bad/" + name; }

void ExpectError(const std::string& path, const std::string& key, const std::string& reason_part) {
  test::ExpectConfigError(LoadTrack, path, key, reason_part);
}

constexpr double kInch = models::kMetersPerInch;

// ------------------------------------------------------------------------------------------
// Shipped tracks.

TEST(LoadTrack, LevelTangent) {
  const models::TrackParams p = LoadTrack(Shipped("level-tangent.yaml"));
  ASSERT_EQ(p.segments.size(), 1u);
  EXPECT_EQ(p.segments[0].type, TrackSegmentType::kTangent);
  EXPECT_DOUBLE_EQ(p.segments[0].length_m, 20000.0);
  EXPECT_EQ(p.segments[0].grade, 0.0);
  EXPECT_DOUBLE_EQ(p.gauge_m, 1.5);  // the model's default
  EXPECT_EQ(p.s_begin_m, 0.0);
  EXPECT_EQ(p.heading_begin_rad, 0.0);
  const models::Track track(p);
  EXPECT_DOUBLE_EQ(track.s_end_m(), 20000.0);
  EXPECT_NEAR((track.Position(12345.0) - Eigen::Vector3d(12345.0, 0.0, 0.0)).norm(), 0.0, 1e-9);
}

TEST(LoadTrack, HillyCurve) {
  const models::TrackParams p = LoadTrack(Shipped("hilly-curve.yaml"));
  ASSERT_EQ(p.segments.size(), 11u);
  EXPECT_DOUBLE_EQ(p.gauge_m, 60.0 * kInch);
  EXPECT_DOUBLE_EQ(p.origin_m.z(), 100.0);
  EXPECT_EQ(p.heading_begin_rad, 0.0);
  const TrackSegmentType types[] = {
      TrackSegmentType::kTangent, TrackSegmentType::kTangent, TrackSegmentType::kSpiral,
      TrackSegmentType::kCurve,   TrackSegmentType::kSpiral,  TrackSegmentType::kTangent,
      TrackSegmentType::kTangent, TrackSegmentType::kSpiral,  TrackSegmentType::kCurve,
      TrackSegmentType::kSpiral,  TrackSegmentType::kTangent};
  for (std::size_t i = 0; i < 11; ++i) EXPECT_EQ(p.segments[i].type, types[i]) << i;
  EXPECT_DOUBLE_EQ(p.segments[1].grade, 0.01);
  EXPECT_DOUBLE_EQ(p.segments[5].grade, -0.012);
  // 3 deg, arc definition: R = 100 ft / (3 pi / 180) = 582.1 m; left: + curvature and the
  // right rail high (e < 0).
  const double r3_m = 100.0 * 12.0 * kInch / (3.0 * models::kPi / 180.0);
  EXPECT_NEAR(r3_m, 582.1, 0.05);
  EXPECT_DOUBLE_EQ(p.segments[3].curvature_1pm, 1.0 / r3_m);
  EXPECT_DOUBLE_EQ(p.segments[3].superelevation_m, -3.0 * kInch);
  EXPECT_DOUBLE_EQ(p.segments[3].length_m, 400.0);
  // Right curve, given by radius: - curvature, left rail high.
  EXPECT_DOUBLE_EQ(p.segments[8].curvature_1pm, -1.0 / 873.0);
  EXPECT_DOUBLE_EQ(p.segments[8].superelevation_m, 2.0 * kInch);
  double total_m = 0.0;
  for (const auto& s : p.segments) total_m += s.length_m;
  EXPECT_DOUBLE_EQ(total_m, 5900.0);

  const models::Track track(p);
  // The left curve turns the track left (psi grows), the right one back (psi falls).
  const double psi_after_left = track.At(2500.0 + 90.0 + 400.0 + 90.0).psi_rad;
  EXPECT_NEAR(psi_after_left, 400.0 / r3_m + 90.0 / r3_m, 1e-12);
  EXPECT_NEAR(track.At(track.s_end_m()).psi_rad, psi_after_left - (500.0 + 60.0) / 873.0, 1e-12);
  EXPECT_LT(track.At(2500.0 + 90.0 + 200.0).phi_rad, 0.0);  // left curve rolls towards -y
}

// ------------------------------------------------------------------------------------------
// Bad files: each names the file and the key.

TEST(LoadTrackErrors, UnknownKey) {
  ExpectError(Bad("track-unknown-key.yaml"), "segments[1].raduis", "unknown key");
}

TEST(LoadTrackErrors, MissingKey) {
  ExpectError(Bad("track-missing-length.yaml"), "segments[1].length", "missing required key");
}

TEST(LoadTrackErrors, GradeInTheWrongUnit) {
  ExpectError(Bad("track-grade-wrong-unit.yaml"), "segments[0].grade", "percentage");
}

TEST(LoadTrackErrors, BadDirection) {
  ExpectError(Bad("track-bad-direction.yaml"), "segments[0].direction", "'left' or 'right'");
}

TEST(LoadTrackErrors, RadiusAndDegree) {
  ExpectError(Bad("track-radius-and-degree.yaml"), "segments[0].degree", "exactly one of");
}

TEST(LoadTrackErrors, CurveTooSharpIsTheModelsLimit) {
  ExpectError(Bad("track-too-sharp.yaml"), "segments[3]",
              "track segment 3 (curve): curvature -0.025 1/m is sharper than the 1/50 m limit");
}

TEST(LoadTrackErrors, TwoSpiralsInARow) {
  ExpectError(Bad("track-two-spirals.yaml"), "segments[2]", "two spirals in a row");
}

TEST(LoadTrackErrors, CurveKeyOnATangent) {
  ExpectError(Bad("track-tangent-with-radius.yaml"), "segments[0].radius", "unknown key");
}

TEST(LoadTrackErrors, BadType) {
  ExpectError(Bad("track-bad-type.yaml"), "segments[0].type", "tangent, spiral, curve");
}

TEST(LoadTrackErrors, SteepGrade) {
  ExpectError(Bad("track-steep-grade.yaml"), "segments[1]", "steeper than the 10 % limit");
}

TEST(LoadTrackErrors, NoSegments) {
  ExpectError(Bad("track-no-segments.yaml"), "segments", "non-empty list");
}

TEST(LoadTrackErrors, StartHeadingWithoutUnit) {
  ExpectError(Bad("track-bad-start.yaml"), "start.heading", "unit");
}

TEST(LoadTrackErrors, FileLevel) {
  ExpectError(Bad("does-not-exist.yaml"), "(file)", "");
  ExpectError(Bad("malformed.yaml"), "(yaml)", "malformed YAML");
}

}  // namespace
}  // namespace brake_hil::config
