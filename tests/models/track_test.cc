#include "models/train/track.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/loader/track_config.h"
#include "models/common/units.h"
#include "tests/test_utilities/malloc_counter.h"

namespace brake_hil::models {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string SourceDir() {
  const char* s = std::getenv("BRAKE_HIL_SOURCE_DIR");
  return s != nullptr && *s != '\0' ? std::string(s) : std::string(".");
}

// Every feature at once: a start offset, graded spirals, a reverse spiral (curvature and cant
// change sign inside it) and a last spiral that runs out to the continuing tangent.
TrackParams MixedParams() {
  TrackParams p;
  p.segments = {
      TangentSegment(200.0, 0.01),
      SpiralSegment(80.0, 0.01),
      CurveSegment(250.0, -0.02, 1.0 / 300.0, -0.10),  // left: right rail high
      SpiralSegment(100.0, 0.0),
      CurveSegment(150.0, 0.005, -1.0 / 200.0, 0.12),  // right: left rail high
      SpiralSegment(60.0, 0.005),
  };
  p.gauge_m = 1.5;
  p.s_begin_m = 1234.5;
  p.origin_m = Eigen::Vector3d(10.0, -5.0, 3.0);
  p.heading_begin_rad = 0.3;
  return p;
}

TrackParams HillyParams() {
  return config::LoadTrack(SourceDir() + "/config/tracks/hilly-curve.yaml");
}

// Segment boundaries: s_begin, s0 of every later segment, s_end.
std::vector<double> Boundaries(const TrackParams& p) {
  std::vector<double> b = {p.s_begin_m};
  for (const auto& seg : p.segments) b.push_back(b.back() + seg.length_m);
  return b;
}

// Interior sample points of every segment, at least `margin` from its ends.
std::vector<double> InteriorSamples(const TrackParams& p, double margin, int per_segment) {
  const std::vector<double> b = Boundaries(p);
  std::vector<double> s;
  for (std::size_t i = 0; i + 1 < b.size(); ++i)
    for (int k = 0; k < per_segment; ++k)
      s.push_back(b[i] + margin + (b[i + 1] - b[i] - 2.0 * margin) * k / (per_segment - 1));
  return s;
}

Eigen::Vector3d TangentOf(const TrackPoint& p) { return Track::Orientation(p).col(0); }

// ------------------------------------------------------------------------------------------

// Four quarter curves of radius R (curvature 1/R) form a circle: after each quarter the
// position is the closed form R (sin psi, 1 - cos psi) about the centre (0, R), and after four
// the track is back at its start with psi = 2 pi. The closed-form curve formula has only
// rounding error (~ eps R per quarter), so 1e-9 m is a generous bound for R = 100 m.
TEST(TrackTest, FourQuarterCurvesCloseTheCircle) {
  const double r_m = 100.0;
  const double quarter_m = 0.5 * kPi * r_m;
  TrackParams p;
  for (int q = 0; q < 4; ++q) p.segments.push_back(CurveSegment(quarter_m, 0.0, 1.0 / r_m, 0.0));
  const Track track(p);
  EXPECT_NEAR(track.s_end_m(), 4.0 * quarter_m, 1e-12);
  for (int q = 0; q <= 4; ++q) {
    const double s = q * quarter_m;
    const double psi = 0.5 * kPi * q;
    const Eigen::Vector3d r = track.Position(s);
    EXPECT_NEAR(r.x(), r_m * std::sin(psi), 1e-9) << "quarter " << q;
    EXPECT_NEAR(r.y(), r_m * (1.0 - std::cos(psi)), 1e-9) << "quarter " << q;
    EXPECT_NEAR(r.z(), 0.0, 1e-15);
    EXPECT_NEAR(track.At(s).psi_rad, psi, 1e-12);
  }
  // Every point lies on the circle, not only the quarter points.
  for (double s = 0.0; s <= 4.0 * quarter_m; s += 7.3)
    EXPECT_NEAR((track.Position(s) - Eigen::Vector3d(0.0, r_m, 0.0)).norm(), r_m, 1e-9);
}

// The same circle on a 2 % grade: the plan view closes (horizontal radius cos(beta) R) and the
// elevation gained is 2 pi R sin(beta), beta = atan(0.02).
TEST(TrackTest, GradedCircleClosesInPlanAndRisesBySinBeta) {
  const double r_m = 100.0;
  const double grade = 0.02;
  const double beta = std::atan(grade);
  TrackParams p;
  for (int q = 0; q < 4; ++q)
    p.segments.push_back(CurveSegment(0.5 * kPi * r_m, grade, 1.0 / r_m, 0.0));
  p.origin_m = Eigen::Vector3d(1.0, 2.0, 3.0);
  const Track track(p);
  const Eigen::Vector3d end = track.Position(track.s_end_m());
  EXPECT_NEAR(end.x(), 1.0, 1e-9);
  EXPECT_NEAR(end.y(), 2.0, 1e-9);
  EXPECT_NEAR(end.z(), 3.0 + 2.0 * kPi * r_m * std::sin(beta), 1e-9);
  EXPECT_NEAR(track.At(0.5 * kPi * r_m).psi_rad, 0.5 * kPi, 1e-12);
  // Horizontal radius cos(beta) R about the centre (1, 2 + cos(beta) R).
  const Eigen::Vector2d centre(1.0, 2.0 + std::cos(beta) * r_m);
  for (double s = 0.0; s <= track.s_end_m(); s += 11.0)
    EXPECT_NEAR((track.Position(s).head<2>() - centre).norm(), std::cos(beta) * r_m, 1e-9);
}

// A^t = Rz Ry Rx is a rotation: A^T A = I and det A = 1 to rounding (a few eps).
TEST(TrackTest, OrientationIsOrthonormal) {
  const Track track(MixedParams());
  for (double s = track.s_begin_m() - 10.0; s < track.s_end_m() + 10.0; s += 3.1) {
    const Eigen::Matrix3d a = Track::Orientation(track.At(s));
    EXPECT_LT((a.transpose() * a - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14)
        << "s = " << s;
    EXPECT_NEAR(a.determinant(), 1.0, 1e-14);
  }
}

// The track tangent t = A^t e_x is dR^t/ds: compare with the central difference
// (R(s+h) - R(s-h)) / 2h. Its error is h^2/6 |R'''| (truncation) + ~4 eps |R| / h (rounding).
// R'' = kappa cos(beta) n, so |R'''| <= |dkappa/ds| + kappa^2 <= 8.4e-5 + 2.5e-5 1/m^2 on the
// mixed track (kappa <= 1/200, dkappa <= (1/300 + 1/200)/100); with h = 0.01 m and |R| < 1500 m
// the bound is 1.8e-9 + 1.4e-10 < 2e-9.
TEST(TrackTest, TangentIsTheDerivativeOfPosition) {
  const TrackParams params = MixedParams();
  const Track track(params);
  const double h = 0.01;
  const double tol = h * h / 6.0 * (8.4e-5 + 2.5e-5) + 4.0 * kEps * 1500.0 / h;
  double worst = 0.0;
  for (const double s : InteriorSamples(params, 2.0 * h, 9)) {
    const Eigen::Vector3d fd = (track.Position(s + h) - track.Position(s - h)) / (2.0 * h);
    const Eigen::Vector3d t = TangentOf(track.At(s));
    EXPECT_NEAR(t.norm(), 1.0, 1e-15);
    const double err = (fd - t).cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    EXPECT_LT(err, tol) << "s = " << s;
  }
  std::printf("tangent vs FD of position: worst %.3g (tolerance %.3g)\n", worst, tol);
}

// dA/ds A^T = [omega]x with omega = kappa e_z + (dphi/ds) t (theta is constant in a segment):
// the header's curvature and dphi/ds are the track frame's angular velocity per metre. Central
// differences of A with h = 0.01 m: truncation h^2/6 |A'''| ~ 2e-5 * (|omega|^3 + 3 |omega|
// |omega'| + |omega''|) < 1e-12 here (|omega| < 7e-3, |omega'| < 1e-4); rounding ~ 4 eps / h =
// 9e-14. Tolerance 1e-10 1/m. The derivatives of the curvature and roll rate are checked the
// same way against central differences of At() (relative 1e-7: those FDs see rounding of
// ~ eps |dphi/ds| / h).
TEST(TrackTest, AngularVelocityMatchesCurvatureAndRollRate) {
  const TrackParams params = MixedParams();
  const Track track(params);
  const double h = 0.01;
  double worst = 0.0;
  for (const double s : InteriorSamples(params, 2.0 * h, 9)) {
    const TrackPoint p = track.At(s);
    const Eigen::Matrix3d a = Track::Orientation(p);
    const Eigen::Matrix3d da =
        (Track::Orientation(track.At(s + h)) - Track::Orientation(track.At(s - h))) / (2.0 * h);
    const Eigen::Matrix3d w = da * a.transpose();
    EXPECT_LT((w + w.transpose()).cwiseAbs().maxCoeff(), 1e-10) << "s = " << s;
    const Eigen::Vector3d omega_fd(w(2, 1), w(0, 2), w(1, 0));
    const Eigen::Vector3d omega =
        p.curvature_1pm * Eigen::Vector3d::UnitZ() + p.dphi_ds_1pm * a.col(0);
    const double err = (omega_fd - omega).cwiseAbs().maxCoeff();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-10) << "s = " << s;

    const TrackPoint lo = track.At(s - h), hi = track.At(s + h);
    EXPECT_NEAR((hi.curvature_1pm - lo.curvature_1pm) / (2.0 * h), p.dcurvature_ds_1pm2,
                1e-7 * std::abs(p.dcurvature_ds_1pm2) + 1e-12);
    EXPECT_NEAR((hi.dphi_ds_1pm - lo.dphi_ds_1pm) / (2.0 * h), p.d2phi_ds2_1pm2,
                1e-7 * std::abs(p.d2phi_ds2_1pm2) + 1e-12);
    EXPECT_NEAR((hi.phi_rad - lo.phi_rad) / (2.0 * h), p.dphi_ds_1pm,
                1e-7 * std::abs(p.dphi_ds_1pm) + 1e-12);
    EXPECT_NEAR((hi.psi_rad - lo.psi_rad) / (2.0 * h), p.curvature_1pm, 1e-10);
  }
  std::printf("angular velocity vs FD of A: worst %.3g 1/m\n", worst);
}

// Spirals: curvature and signed superelevation are linear in s from the previous segment's
// end to the next one's start (zero beyond the track ends); phi = asin(e / gauge); the heading
// change over the spiral is the integral of the linear curvature, L (k0 + k1) / 2.
TEST(TrackTest, SpiralCurvatureAndSuperelevationAreLinear) {
  const TrackParams params = MixedParams();
  const Track track(params);
  const std::vector<double> b = Boundaries(params);
  struct Case {
    int segment;
    double k0, k1, e0, e1;
  };
  const Case cases[] = {
      {1, 0.0, 1.0 / 300.0, 0.0, -0.10},
      {3, 1.0 / 300.0, -1.0 / 200.0, -0.10, 0.12},
      {5, -1.0 / 200.0, 0.0, 0.12, 0.0},
  };
  for (const Case& c : cases) {
    const double s0 = b[static_cast<std::size_t>(c.segment)];
    const double len = b[static_cast<std::size_t>(c.segment) + 1] - s0;
    for (int k = 0; k <= 10; ++k) {
      const double f = k / 10.0;
      // The last sample of a spiral is its end; At(s0 + len) belongs to the next segment
      // (or is the last spiral's end point), where the values are the same by continuity.
      const TrackPoint p = track.At(s0 + f * len);
      EXPECT_NEAR(p.curvature_1pm, c.k0 + f * (c.k1 - c.k0), 1e-15) << c.segment << " " << f;
      EXPECT_NEAR(p.superelevation_m, c.e0 + f * (c.e1 - c.e0), 1e-15) << c.segment << " " << f;
      EXPECT_NEAR(p.phi_rad, std::asin(p.superelevation_m / params.gauge_m), 1e-15);
      EXPECT_NEAR(p.sin_phi, std::sin(p.phi_rad), 1e-15);
      EXPECT_NEAR(p.cos_phi, std::cos(p.phi_rad), 1e-15);
      if (k < 10) {
        EXPECT_EQ(p.segment, c.segment);
        EXPECT_NEAR(p.dcurvature_ds_1pm2, (c.k1 - c.k0) / len, 1e-18);
        EXPECT_NEAR(p.dphi_ds_1pm, (c.e1 - c.e0) / len / (params.gauge_m * std::cos(p.phi_rad)),
                    1e-15);
      }
    }
    EXPECT_NEAR(track.At(s0 + len).psi_rad - track.At(s0).psi_rad, 0.5 * len * (c.k0 + c.k1),
                1e-14);
  }
  // Tangents and curves have no spiral derivatives.
  for (const double s : {b[0] + 50.0, b[2] + 50.0, b[4] + 50.0}) {
    const TrackPoint p = track.At(s);
    EXPECT_EQ(p.dcurvature_ds_1pm2, 0.0);
    EXPECT_EQ(p.dphi_ds_1pm, 0.0);
    EXPECT_EQ(p.d2phi_ds2_1pm2, 0.0);
  }
}

// The spiral's Gauss-Legendre position against an independent composite Simpson rule of
// t(s) = (cos b cos psi, cos b sin psi, sin b) with 20 000 intervals per spiral: Simpson's
// truncation L h^4 / 180 max|psi'|^4 ~ 1e-20 m and its rounding ~ sqrt(N) eps L ~ 1e-12 m, so
// agreement to 1e-9 m shows the quadrature meets (by far) its 1e-6 m requirement.
TEST(TrackTest, SpiralPositionMatchesIndependentQuadrature) {
  const TrackParams params = MixedParams();
  const Track track(params);
  const std::vector<double> b = Boundaries(params);
  double worst = 0.0;
  for (const int i : {1, 3, 5}) {
    const double s0 = b[static_cast<std::size_t>(i)];
    const double len = params.segments[static_cast<std::size_t>(i)].length_m;
    const double beta = std::atan(params.segments[static_cast<std::size_t>(i)].grade);
    const int n = 20000;
    const double h = len / n;
    auto t = [&](double s) {
      const double psi = track.At(std::min(s, s0 + len - 1e-12)).psi_rad;
      return Eigen::Vector3d(std::cos(beta) * std::cos(psi), std::cos(beta) * std::sin(psi),
                             std::sin(beta));
    };
    Eigen::Vector3d sum = t(s0) + t(s0 + len);
    for (int k = 1; k < n; ++k) sum += (k % 2 == 1 ? 4.0 : 2.0) * t(s0 + k * h);
    const Eigen::Vector3d expected = track.Position(s0) + h / 3.0 * sum;
    const double err = (track.Position(s0 + len) - expected).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-9) << "spiral " << i;
    // Also part-way (the run-time query integrates [s0, s] only).
    const double mid = s0 + 0.37 * len;
    Eigen::Vector3d part = t(s0) + t(mid);
    const double hm = (mid - s0) / n;
    for (int k = 1; k < n; ++k) part += (k % 2 == 1 ? 4.0 : 2.0) * t(s0 + k * hm);
    EXPECT_LT((track.Position(mid) - (track.Position(s0) + hm / 3.0 * part)).norm(), 1e-9);
  }
  std::printf("spiral position vs Simpson: worst %.3g m\n", worst);
}

// The elevation is exactly piecewise linear: z = z0 + sum sin(atan(grade_i)) * length within
// each segment, and Position().z() agrees with At().z_m.
TEST(TrackTest, ElevationIsExactPiecewiseLinear) {
  const TrackParams params = HillyParams();
  const Track track(params);
  double z0 = params.origin_m.z();
  double s0 = params.s_begin_m;
  for (const auto& seg : params.segments) {
    const double sb = std::sin(std::atan(seg.grade));
    for (int k = 0; k <= 8; ++k) {
      const double u = seg.length_m * k / 8.0;
      const double z = z0 + sb * u;
      EXPECT_NEAR(track.At(s0 + u).z_m, z, 1e-12);
      EXPECT_NEAR(track.Position(s0 + u).z(), z, 1e-12);
      if (k < 8) {
        EXPECT_EQ(track.At(s0 + u).grade, seg.grade);
      }
    }
    z0 += sb * seg.length_m;
    s0 += seg.length_m;
  }
  // The hilly track rises 15 m on its 1 % grade and falls 14.4 m on its -1.2 %.
  EXPECT_NEAR(track.Position(track.s_end_m()).z(),
              100.0 + 1500.0 * std::sin(std::atan(0.01)) - 1200.0 * std::sin(std::atan(0.012)),
              1e-12);
}

// At every boundary of the hilly track the position, heading and elevation are continuous:
// the left limit is extrapolated from d = 1e-6 m before the boundary (error d^2 kappa / 2 <
// 1e-15 m) and must agree with the value at the boundary to rounding (eps * 6 km ~ 1e-12 m).
// Curvature and superelevation are continuous where a spiral joins (their left limits are
// extrapolated with the spiral's slope); theta jumps at grade breaks (documented).
TEST(TrackTest, ContinuousAtEverySegmentBoundary) {
  for (const TrackParams& params : {HillyParams(), MixedParams()}) {
    const Track track(params);
    const std::vector<double> b = Boundaries(params);
    const double d = 1e-6;
    for (std::size_t i = 1; i + 1 < b.size(); ++i) {
      const double s = b[i];
      const TrackPoint left = track.At(s - d);
      const TrackPoint right = track.At(s);
      ASSERT_EQ(left.segment, static_cast<int>(i) - 1);
      ASSERT_EQ(right.segment, static_cast<int>(i));
      const Eigen::Vector3d r_left = track.Position(s - d) + d * TangentOf(left);
      EXPECT_LT((r_left - track.Position(s)).norm(), 1e-9) << "boundary " << i;
      EXPECT_NEAR(left.psi_rad + d * left.curvature_1pm, right.psi_rad, 1e-12) << i;
      EXPECT_NEAR(left.z_m - d * left.sin_theta, right.z_m, 1e-9) << i;
      const bool spiral_joint = params.segments[i - 1].type == TrackSegmentType::kSpiral ||
                                params.segments[i].type == TrackSegmentType::kSpiral;
      if (spiral_joint) {
        // Extrapolated with the left slope (dkappa/ds; de/ds = g cos(phi) dphi/ds); the
        // residual is rounding of s - d (eps * 6 km ~ 1e-12 m, times slopes < 1e-4).
        EXPECT_NEAR(left.curvature_1pm + d * left.dcurvature_ds_1pm2, right.curvature_1pm, 1e-15)
            << i;
        const double de_ds = params.gauge_m * left.cos_phi * left.dphi_ds_1pm;
        EXPECT_NEAR(left.superelevation_m + d * de_ds, right.superelevation_m, 1e-14) << i;
      }
    }
  }
}

// The hint never changes a result: a carried hint, no hint and wrong hints give bit-identical
// points and positions, before, on and beyond the track.
TEST(TrackTest, HintDoesNotChangeResults) {
  const TrackParams params = MixedParams();
  const Track track(params);
  int carried = 0;
  for (double s = track.s_begin_m() - 30.0; s < track.s_end_m() + 30.0; s += 0.37) {
    const TrackPoint ref = track.At(s);
    const Eigen::Vector3d ref_r = track.Position(s);
    for (int start : {carried, -7, 0, 3, 5, 6, 1000}) {
      int h = start;
      const TrackPoint p = track.At(s, &h);
      EXPECT_EQ(h, ref.segment);
      EXPECT_EQ(p.segment, ref.segment);
      EXPECT_EQ(p.psi_rad, ref.psi_rad);
      EXPECT_EQ(p.theta_rad, ref.theta_rad);
      EXPECT_EQ(p.phi_rad, ref.phi_rad);
      EXPECT_EQ(p.curvature_1pm, ref.curvature_1pm);
      EXPECT_EQ(p.dphi_ds_1pm, ref.dphi_ds_1pm);
      EXPECT_EQ(p.d2phi_ds2_1pm2, ref.d2phi_ds2_1pm2);
      EXPECT_EQ(p.superelevation_m, ref.superelevation_m);
      EXPECT_EQ(p.z_m, ref.z_m);
      int hr = start;
      EXPECT_EQ(track.Position(s, &hr), ref_r);
      EXPECT_EQ(hr, ref.segment);
    }
    track.At(s, &carried);
  }
  // Exactly on boundaries the later segment holds s.
  const std::vector<double> b = Boundaries(params);
  for (std::size_t i = 0; i + 1 < b.size(); ++i) {
    int h = static_cast<int>(i) - 1;
    EXPECT_EQ(track.At(b[i], &h).segment, static_cast<int>(i));
  }
}

// Beyond the ends the track is a tangent with the end segment's grade and heading: no
// curvature or cant, positions on the straight line through the end point.
TEST(TrackTest, QueriesBeyondTheEnds) {
  const TrackParams params = MixedParams();
  const Track track(params);
  const int n = track.num_segments();
  ASSERT_EQ(n, 6);

  int h = 3;
  const TrackPoint before = track.At(track.s_begin_m() - 50.0, &h);
  EXPECT_EQ(h, 0);
  EXPECT_EQ(before.segment, 0);
  EXPECT_EQ(before.curvature_1pm, 0.0);
  EXPECT_EQ(before.superelevation_m, 0.0);
  EXPECT_EQ(before.phi_rad, 0.0);
  EXPECT_EQ(before.grade, 0.01);
  EXPECT_NEAR(before.psi_rad, 0.3, 0.0);
  const Eigen::Vector3d t0 = TangentOf(track.At(track.s_begin_m()));
  EXPECT_LT((track.Position(track.s_begin_m() - 50.0) - (params.origin_m - 50.0 * t0)).norm(),
            1e-12);
  EXPECT_NEAR(before.z_m, 3.0 - 50.0 * std::sin(std::atan(0.01)), 1e-12);

  const TrackPoint end = track.At(track.s_end_m());
  const TrackPoint after = track.At(track.s_end_m() + 70.0, &h);
  EXPECT_EQ(h, n - 1);
  EXPECT_EQ(after.segment, n - 1);
  EXPECT_EQ(after.curvature_1pm, 0.0);
  EXPECT_EQ(after.superelevation_m, 0.0);
  EXPECT_EQ(after.dphi_ds_1pm, 0.0);
  EXPECT_EQ(after.grade, 0.005);
  EXPECT_NEAR(after.psi_rad, end.psi_rad, 1e-15);
  // The last spiral ran out to zero, so the extension is smooth.
  EXPECT_NEAR(end.curvature_1pm, 0.0, 1e-18);
  EXPECT_NEAR(end.superelevation_m, 0.0, 1e-17);
  const Eigen::Vector3d r_end = track.Position(track.s_end_m());
  EXPECT_LT((track.Position(track.s_end_m() + 70.0) - (r_end + 70.0 * TangentOf(end))).norm(),
            1e-12);
  EXPECT_NEAR(after.z_m, track.Position(track.s_end_m() + 70.0).z(), 1e-12);
}

// At(), Position() and Orientation() allocate nothing (the 1 kHz loop calls them per car).
TEST(TrackTest, QueriesAllocateNothing) {
  const Track track(MixedParams());
  std::int64_t count = -1;
  double sum = 0.0;
  {
    test::MallocCounter counter;
    int h = 0;
    for (int k = 0; k < 10000; ++k) {
      const double s = track.s_begin_m() - 20.0 + 0.09 * k;
      const TrackPoint p = track.At(s, &h);
      sum += p.psi_rad + track.Position(s, &h).x() + Track::Orientation(p)(1, 2);
      sum += track.At(s + 400.0).phi_rad;  // no hint: binary search
    }
    count = counter.count();
  }
  EXPECT_EQ(count, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// ------------------------------------------------------------------------------------------
// Validation: each bad input names the segment and the limit.

std::string ConstructError(const TrackParams& p) {
  try {
    const Track t(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

void ExpectRejected(const TrackParams& p, const std::string& part) {
  const std::string what = ConstructError(p);
  EXPECT_NE(what.find(part), std::string::npos) << "message: " << what;
}

TEST(TrackTest, RejectsBadParameters) {
  TrackParams p;
  ExpectRejected(p, "at least one segment");

  p.segments = {TangentSegment(100.0, 0.0), TangentSegment(100.0, 0.0), TangentSegment(100.0, 0.0),
                CurveSegment(100.0, 0.0, 0.05, 0.0)};
  ExpectRejected(p, "track segment 3 (curve): curvature 0.05 1/m is sharper than the 1/50 m limit");
  p.segments[3] = CurveSegment(100.0, 0.0, -0.021, 0.0);
  ExpectRejected(p, "track segment 3 (curve): curvature -0.021 1/m");
  p.segments[3] =
      CurveSegment(100.0, 0.0, 0.02, -1.5);  // exactly 1/50 m is allowed, |e| = gauge not
  ExpectRejected(p, "track segment 3 (curve): superelevation -1.5 m");
  p.segments[3] = CurveSegment(100.0, 0.0, 0.01, 0.1);
  EXPECT_EQ(ConstructError(p), "(no exception)");

  p.segments[1] = TangentSegment(0.0, 0.0);
  ExpectRejected(p, "track segment 1 (tangent): length 0 m");
  p.segments[1] = TangentSegment(std::nan(""), 0.0);
  ExpectRejected(p, "track segment 1 (tangent): length");
  p.segments[1] = TangentSegment(100.0, 0.11);
  ExpectRejected(p, "track segment 1 (tangent): grade 11 % is steeper than the 10 % limit");
  p.segments[1] = CurveSegment(100.0, 0.0, 0.0, 0.0);
  p.segments[1].type = TrackSegmentType::kTangent;
  p.segments[1].curvature_1pm = 0.001;
  ExpectRejected(p, "track segment 1 (tangent): a tangent has zero curvature");
  p.segments[1] = SpiralSegment(50.0, 0.0);
  p.segments[2] = SpiralSegment(50.0, 0.0);
  ExpectRejected(p, "track segment 2 (spiral): two spirals in a row");
  p.segments[2] = TangentSegment(100.0, 0.0);
  EXPECT_EQ(ConstructError(p), "(no exception)");

  p.gauge_m = 0.0;
  ExpectRejected(p, "track gauge");
  p.gauge_m = 1.5;
  p.heading_begin_rad = std::numeric_limits<double>::infinity();
  ExpectRejected(p, "track start");
  p.heading_begin_rad = 0.0;

  // Finite but huge geometry (found by fuzz_config: a 1e300 m spiral overflowed into undefined
  // behaviour): segments up to 1000 km, start coordinates within +-1e9 m.
  p.segments[1] = TangentSegment(1.0e6, 0.0);
  EXPECT_EQ(ConstructError(p), "(no exception)");
  p.segments[1] = TangentSegment(1.0e6 + 1.0, 0.0);
  ExpectRejected(p, "track segment 1 (tangent): length 1e+06 m is longer than the 1000 km limit");
  p.segments[1] = SpiralSegment(1.0e300, 0.0);
  ExpectRejected(p, "track segment 1 (spiral): length 1e+300 m is longer than the 1000 km limit");
  p.segments[1] = SpiralSegment(50.0, 0.0);
  p.s_begin_m = 2.0e9;
  ExpectRejected(p, "track start: s and origin must be within +-1e9 m");
  p.s_begin_m = 0.0;
  p.origin_m.x() = -1.0e12;
  ExpectRejected(p, "track start: s and origin must be within +-1e9 m");
}

// A spiral first or last runs from / to the continuing tangent (zero curvature and cant).
TEST(TrackTest, FirstAndLastSpiralsRunFromAndToZero) {
  TrackParams p;
  p.segments = {SpiralSegment(60.0, 0.0), CurveSegment(100.0, 0.0, 0.01, -0.1),
                SpiralSegment(60.0, 0.0)};
  const Track track(p);
  EXPECT_EQ(track.At(0.0).curvature_1pm, 0.0);
  EXPECT_NEAR(track.At(30.0).curvature_1pm, 0.005, 1e-18);
  EXPECT_NEAR(track.At(30.0).superelevation_m, -0.05, 1e-17);
  EXPECT_NEAR(track.At(track.s_end_m()).curvature_1pm, 0.0, 1e-18);
  EXPECT_NEAR(track.At(track.s_end_m() - 15.0).superelevation_m, -0.025, 1e-17);
}

}  // namespace
}  // namespace brake_hil::models
