#pragma once

// Track geometry as functions of the arc length s (paper eqs 28-30): the body/track frame of a
// car at s has its origin R^t(s) on the track centreline at top of rail and orientation
// A^t(s) = Rz(psi) Ry(theta) Rx(phi), three Euler angles that are functions of s only:
//   psi   heading (yaw about the global Z, up), dpsi/ds = curvature (+ = curving left);
//   theta pitch, theta = -atan(grade) (a rising grade pitches the nose up, i.e. theta < 0,
//         because Ry(theta) e_x = (cos theta, 0, -sin theta));
//   phi   roll (cant), phi = asin(e / gauge) with e the signed superelevation: e > 0 lifts the
//         left rail (Rx(phi) takes +y, left, towards +z), as in a right-hand curve.
// The track tangent is t(s) = dR^t/ds = A^t(s) e_x (unit: s is the arc length in 3D).
//
// Segments: tangent (kappa = 0, e = 0), circular curve (constant kappa and e) and spiral
// (clothoid transition: kappa and e linear in s from the previous segment's end values to the
// next segment's start values). Grade is constant within a segment; a grade change between
// segments is a break (no vertical curve), so the elevation z(s) is continuous and piecewise
// linear and theta jumps there (documented limitation).
//
// Everything is computed once by the constructor; the queries are allocation-free, O(1) with a
// good hint (the segment of the previous query) and O(log n) without. Beyond the ends the
// track continues as a tangent with the end segment's grade.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace brake_hil::models {

enum class TrackSegmentType : std::uint8_t { kTangent = 0, kCurve = 1, kSpiral = 2 };

/// One segment as given in config/tracks/*.yaml (SI, signed).
struct TrackSegmentParams {
  TrackSegmentType type{TrackSegmentType::kTangent};
  double length_m{0.0};
  double grade{0.0};  ///< rise over horizontal run (0.01 = 1 %), + = uphill in +s
  /// Curves only: dpsi/ds, 1/m, + = left-hand curve. Tangent: 0. Spiral: ignored (from the
  /// neighbours).
  double curvature_1pm{0.0};
  /// Curves only: signed superelevation, m (+ = left rail high, a right-hand curve's outer
  /// rail). Tangent: 0. Spiral: ignored (from the neighbours).
  double superelevation_m{0.0};
};

/// Segment builders (SI; see TrackSegmentParams).
inline TrackSegmentParams TangentSegment(double length_m, double grade = 0.0) {
  return {TrackSegmentType::kTangent, length_m, grade, 0.0, 0.0};
}
inline TrackSegmentParams SpiralSegment(double length_m, double grade = 0.0) {
  return {TrackSegmentType::kSpiral, length_m, grade, 0.0, 0.0};
}
inline TrackSegmentParams CurveSegment(double length_m, double grade, double curvature_1pm,
                                       double superelevation_m) {
  return {TrackSegmentType::kCurve, length_m, grade, curvature_1pm, superelevation_m};
}

struct TrackParams {
  std::vector<TrackSegmentParams> segments;  ///< in +s order, at least one
  /// Distance between the rails' contact points for superelevation -> cant: 1.5 m for
  /// standard gauge (1435 mm + one 72 mm railhead width, AREMA practice uses 60 in).
  double gauge_m{1.5};
  double s_begin_m{0.0};              ///< arc length at the start of the first segment
  Eigen::Vector3d origin_m{0, 0, 0};  ///< R^t(s_begin)
  double heading_begin_rad{0.0};      ///< psi(s_begin)
};

/// A level tangent of `length_m` from s = 0 (beyond its ends the track continues straight, so
/// it is a level tangent without end): the default track.
inline TrackParams LevelTangentTrack(double length_m = 20000.0) {
  TrackParams p;
  p.segments.push_back(TangentSegment(length_m));
  return p;
}

/// The track frame at one s, and the s-derivatives the trajectory-coordinate equations need.
struct TrackPoint {
  double psi_rad{0.0}, theta_rad{0.0}, phi_rad{0.0};  ///< Euler angles of A^t (see top)
  double sin_theta{0.0}, cos_theta{1.0}, sin_phi{0.0}, cos_phi{1.0};
  double curvature_1pm{0.0};       ///< dpsi/ds
  double dcurvature_ds_1pm2{0.0};  ///< d2psi/ds2 (spirals)
  double dphi_ds_1pm{0.0};         ///< roll rate along the track (spirals)
  double d2phi_ds2_1pm2{0.0};      ///< second derivative of the roll (spirals)
  double grade{0.0};               ///< rise / run of the segment (tan(-theta))
  double superelevation_m{0.0};    ///< signed e
  double z_m{0.0};                 ///< elevation of R^t (exact: piecewise linear in s)
  int segment{0};                  ///< index of the segment (or 0 / n-1 beyond the ends)
};

class Track {
 public:
  /// Validates (at least one segment, lengths in (0, 1000 km], |grade| <= 0.1, |curvature| <=
  /// 1/50 m, |e| < gauge, a spiral not first or last unless it runs to/from zero, no two spirals
  /// in a row, gauge > 0, finite values, start s and origin within +-1e9 m) and precomputes the
  /// segment start values (s, psi, R, z) and the spirals' end values. Throws std::invalid_argument
  /// naming the segment index.
  explicit Track(const TrackParams& params);

  double s_begin_m() const noexcept { return s_begin_m_; }
  double s_end_m() const noexcept { return s_end_m_; }
  int num_segments() const noexcept { return static_cast<int>(seg_.size()); }
  const TrackParams& params() const noexcept { return params_; }

  /// Track frame at s. `hint` (in/out, may be null) is the segment to try first; it is set
  /// to the segment found. Allocation-free.
  TrackPoint At(double s_m, int* hint = nullptr) const noexcept;

  /// R^t(s), the global position of the frame origin (paper eq 29 with u^ir = 0). Closed form
  /// on tangents and curves, Gauss-Legendre quadrature of t(s) on spirals.
  Eigen::Vector3d Position(double s_m, int* hint = nullptr) const noexcept;

  /// A^t from the point's Euler angles: Rz(psi) Ry(theta) Rx(phi).
  static Eigen::Matrix3d Orientation(const TrackPoint& p) noexcept;

 private:
  struct Segment {
    TrackSegmentType type;
    double s0_m, length_m;
    double grade, theta_rad, sin_theta, cos_theta;
    double kappa0_1pm, kappa1_1pm;  // curvature at start and end (equal but for spirals)
    double e0_m, e1_m;              // signed superelevation at start and end
    double psi0_rad;                // heading at the start
    double z0_m;                    // elevation at the start
    Eigen::Vector3d r0_m;           // position at the start
    // Derived (constructor): constant roll on tangents and curves, the spirals' slopes and the
    // number of Gauss-Legendre sub-intervals used to integrate a spiral's tangent.
    double phi_rad{0.0}, sin_phi{0.0}, cos_phi{1.0};
    double dkappa_ds_1pm2{0.0}, de_ds{0.0};
    int quadrature_intervals{1};
  };
  int Find(double s_m, int* hint) const noexcept;
  // R^t(s0 + u) - R^t(s0) of a segment, 0 <= u <= length (extrapolates the formulas outside).
  static Eigen::Vector3d Offset(const Segment& g, double u_m) noexcept;

  TrackParams params_;
  std::vector<Segment> seg_;
  std::vector<double> s0_m_;  // seg_[i].s0_m, for the binary search
  double s_begin_m_{0.0}, s_end_m_{0.0};
  double psi_end_rad_{0.0};           // heading at s_end
  Eigen::Vector3d r_end_m_{0, 0, 0};  // R^t(s_end)
};

}  // namespace brake_hil::models
