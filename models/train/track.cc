#include "models/train/track.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace brake_hil::models {
namespace {

constexpr double kMaxAbsGrade = 0.1;          // 10 %: far beyond any adhesion railway
constexpr double kMaxAbsCurvature1pm = 0.02;  // 1/50 m: tighter than any industrial siding
// Sizes that keep the arithmetic finite (and a spiral's quadrature interval count an int):
// 1000 km per segment, 1e9 m for the start coordinates.
constexpr double kMaxSegmentLengthM = 1e6;
constexpr double kMaxAbsStartM = 1e9;

// 8-point Gauss-Legendre rule on [-1, 1]: nodes +-kGlX[i], weights kGlW[i] (exact for degree 15).
constexpr std::array<double, 4> kGlX = {0.18343464249564981, 0.52553240991632899,
                                        0.79666647741362684, 0.96028985649753629};
constexpr std::array<double, 4> kGlW = {0.36268378337836199, 0.31370664587788738,
                                        0.22238103445337445, 0.10122853629037618};

// Largest heading change |dpsi| over one quadrature sub-interval. The 8-point rule's error on
// h [cos psi, sin psi] is ~ 1.7e-23 h (h max|psi'|)^16 for a quadratic psi; at 0.5 rad per
// sub-interval that is ~ 3e-28 h, i.e. far below 1e-6 m (and below double rounding) for any
// spiral length.
constexpr double kMaxHeadingPerInterval = 0.5;

const char* TypeName(TrackSegmentType t) {
  switch (t) {
    case TrackSegmentType::kTangent:
      return "tangent";
    case TrackSegmentType::kCurve:
      return "curve";
    case TrackSegmentType::kSpiral:
      return "spiral";
  }
  return "unknown";
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

[[noreturn]] void FailSegment(std::size_t i, TrackSegmentType t, const std::string& why) {
  throw std::invalid_argument("track segment " + std::to_string(i) + " (" + TypeName(t) +
                              "): " + why);
}

// sin(x/2) * 2 / k with x = k u, well conditioned for k -> 0: the chord factor of a curve.
double ChordLength(double kappa, double u) noexcept {
  const double half = 0.5 * kappa * u;
  if (std::abs(half) < 1e-4) return u * (1.0 - half * half / 6.0);  // error < u * 1e-18
  return std::sin(half) / (0.5 * kappa);
}

}  // namespace

Track::Track(const TrackParams& params) : params_(params) {
  const std::size_t n = params.segments.size();
  if (n == 0) throw std::invalid_argument("track: needs at least one segment");
  if (!std::isfinite(params.gauge_m) || !(params.gauge_m > 0.0))
    throw std::invalid_argument("track gauge: must be > 0 and finite (got " + Num(params.gauge_m) +
                                " m)");
  if (!std::isfinite(params.s_begin_m) || !params.origin_m.allFinite() ||
      !std::isfinite(params.heading_begin_rad))
    throw std::invalid_argument("track start: s, origin and heading must be finite");
  if (!(std::abs(params.s_begin_m) <= kMaxAbsStartM) ||
      !(params.origin_m.cwiseAbs().maxCoeff() <= kMaxAbsStartM))
    throw std::invalid_argument("track start: s and origin must be within +-1e9 m");
  const double gauge = params.gauge_m;

  // Per-segment checks.
  for (std::size_t i = 0; i < n; ++i) {
    const TrackSegmentParams& p = params.segments[i];
    if (p.type != TrackSegmentType::kTangent && p.type != TrackSegmentType::kCurve &&
        p.type != TrackSegmentType::kSpiral)
      FailSegment(i, p.type, "unknown segment type");
    if (!std::isfinite(p.length_m) || !(p.length_m > 0.0))
      FailSegment(i, p.type, "length " + Num(p.length_m) + " m must be > 0 and finite");
    if (p.length_m > kMaxSegmentLengthM)
      FailSegment(i, p.type, "length " + Num(p.length_m) + " m is longer than the 1000 km limit");
    if (!std::isfinite(p.grade) || std::abs(p.grade) > kMaxAbsGrade)
      FailSegment(i, p.type, "grade " + Num(100.0 * p.grade) + " % is steeper than the 10 % limit");
    if (!std::isfinite(p.curvature_1pm) || !std::isfinite(p.superelevation_m))
      FailSegment(i, p.type, "curvature and superelevation must be finite");
    if (p.type == TrackSegmentType::kTangent &&
        (p.curvature_1pm != 0.0 || p.superelevation_m != 0.0))
      FailSegment(i, p.type,
                  "a tangent has zero curvature and superelevation (got " + Num(p.curvature_1pm) +
                      " 1/m, " + Num(p.superelevation_m) + " m)");
    if (p.type == TrackSegmentType::kCurve) {
      if (std::abs(p.curvature_1pm) > kMaxAbsCurvature1pm)
        FailSegment(i, p.type,
                    "curvature " + Num(p.curvature_1pm) + " 1/m is sharper than the 1/50 m limit");
      if (!(std::abs(p.superelevation_m) < gauge))
        FailSegment(i, p.type,
                    "superelevation " + Num(p.superelevation_m) +
                        " m must be smaller in magnitude than the gauge " + Num(gauge) + " m");
    }
    if (p.type == TrackSegmentType::kSpiral && i > 0 &&
        params.segments[i - 1].type == TrackSegmentType::kSpiral)
      FailSegment(i, p.type,
                  "two spirals in a row (segment " + std::to_string(i - 1) + " is a spiral too)");
  }

  // End values of each segment's curvature and superelevation; a spiral takes its neighbours'
  // (a first or last spiral runs from/to the tangent the track continues with beyond the end:
  // zero curvature and superelevation).
  seg_.resize(n);
  s0_m_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const TrackSegmentParams& p = params.segments[i];
    Segment& g = seg_[i];
    g.type = p.type;
    g.length_m = p.length_m;
    g.grade = p.grade;
    g.theta_rad = -std::atan(p.grade);
    const double inv_hyp = 1.0 / std::sqrt(1.0 + p.grade * p.grade);
    g.sin_theta = -p.grade * inv_hyp;
    g.cos_theta = inv_hyp;
    if (p.type == TrackSegmentType::kSpiral) {
      const bool has_prev = i > 0;
      const bool has_next = i + 1 < n;
      g.kappa0_1pm = has_prev ? params.segments[i - 1].curvature_1pm : 0.0;
      g.e0_m = has_prev ? params.segments[i - 1].superelevation_m : 0.0;
      g.kappa1_1pm = has_next ? params.segments[i + 1].curvature_1pm : 0.0;
      g.e1_m = has_next ? params.segments[i + 1].superelevation_m : 0.0;
      g.dkappa_ds_1pm2 = (g.kappa1_1pm - g.kappa0_1pm) / g.length_m;
      g.de_ds = (g.e1_m - g.e0_m) / g.length_m;
      const double max_turn = std::max(std::abs(g.kappa0_1pm), std::abs(g.kappa1_1pm)) * g.length_m;
      g.quadrature_intervals =
          std::max(1, static_cast<int>(std::ceil(max_turn / kMaxHeadingPerInterval)));
      g.phi_rad = 0.0;
      g.sin_phi = 0.0;
      g.cos_phi = 1.0;
    } else {
      g.kappa0_1pm = g.kappa1_1pm = p.curvature_1pm;
      g.e0_m = g.e1_m = p.superelevation_m;
      g.dkappa_ds_1pm2 = 0.0;
      g.de_ds = 0.0;
      g.quadrature_intervals = 1;
      g.sin_phi = p.superelevation_m / gauge;
      g.cos_phi = std::sqrt(1.0 - g.sin_phi * g.sin_phi);
      g.phi_rad = std::asin(g.sin_phi);
    }
  }

  // Start values: s, psi, z, R chained through the segments.
  double s = params.s_begin_m;
  double psi = params.heading_begin_rad;
  Eigen::Vector3d r = params.origin_m;
  for (std::size_t i = 0; i < n; ++i) {
    Segment& g = seg_[i];
    g.s0_m = s;
    g.psi0_rad = psi;
    g.r0_m = r;
    g.z0_m = r.z();
    s0_m_[i] = s;
    const double L = g.length_m;
    psi += g.kappa0_1pm * L + 0.5 * g.dkappa_ds_1pm2 * L * L;
    r += Offset(g, L);
    s += L;
  }
  s_begin_m_ = params.s_begin_m;
  s_end_m_ = s;
  psi_end_rad_ = psi;
  r_end_m_ = r;
}

Eigen::Vector3d Track::Offset(const Segment& g, double u) noexcept {
  const double sin_beta = -g.sin_theta;  // dz/ds
  const double cos_beta = g.cos_theta;   // horizontal run per unit s
  Eigen::Vector3d d;
  d.z() = sin_beta * u;
  if (g.type != TrackSegmentType::kSpiral) {
    // psi = psi0 + kappa u: X' = cos(beta) cos(psi), Y' = cos(beta) sin(psi), integrated in
    // closed form as a chord of length 2 sin(kappa u / 2) / kappa along the mean heading.
    const double kappa = g.kappa0_1pm;
    const double chord = cos_beta * ChordLength(kappa, u);
    const double psi_mid = g.psi0_rad + 0.5 * kappa * u;
    d.x() = chord * std::cos(psi_mid);
    d.y() = chord * std::sin(psi_mid);
    return d;
  }
  // Spiral: psi = psi0 + kappa0 w + dkappa w^2 / 2; composite 8-point Gauss-Legendre.
  const int m = g.quadrature_intervals;
  const double h = u / m;
  double x = 0.0, y = 0.0;
  for (int j = 0; j < m; ++j) {
    const double mid = (j + 0.5) * h;
    for (std::size_t k = 0; k < kGlX.size(); ++k) {
      const double dw = 0.5 * h * kGlX[k];
      const double w_lo = mid - dw, w_hi = mid + dw;
      const double psi_lo = g.psi0_rad + w_lo * (g.kappa0_1pm + 0.5 * g.dkappa_ds_1pm2 * w_lo);
      const double psi_hi = g.psi0_rad + w_hi * (g.kappa0_1pm + 0.5 * g.dkappa_ds_1pm2 * w_hi);
      x += kGlW[k] * (std::cos(psi_lo) + std::cos(psi_hi));
      y += kGlW[k] * (std::sin(psi_lo) + std::sin(psi_hi));
    }
  }
  const double scale = 0.5 * h * cos_beta;
  d.x() = scale * x;
  d.y() = scale * y;
  return d;
}

int Track::Find(double s_m, int* hint) const noexcept {
  const int n = static_cast<int>(seg_.size());
  // Segment i holds [s0_i, s0_{i+1}); the first one also everything before, the last one
  // everything after. Same rule as the binary search below, so a hint never changes a result.
  auto holds = [this, n, s_m](int i) {
    return i >= 0 && i < n && (i == 0 || s_m >= s0_m_[static_cast<std::size_t>(i)]) &&
           (i == n - 1 || s_m < s0_m_[static_cast<std::size_t>(i) + 1]);
  };
  int i = -1;
  if (hint != nullptr) {
    const int h = *hint;
    if (holds(h)) {
      i = h;
    } else if (holds(h + 1)) {
      i = h + 1;
    } else if (holds(h - 1)) {
      i = h - 1;
    }
  }
  if (i < 0) {
    const auto it = std::upper_bound(s0_m_.begin(), s0_m_.end(), s_m);
    i = std::clamp(static_cast<int>(it - s0_m_.begin()) - 1, 0, n - 1);
  }
  if (hint != nullptr) *hint = i;
  return i;
}

TrackPoint Track::At(double s_m, int* hint) const noexcept {
  const int i = Find(s_m, hint);
  const Segment& g = seg_[static_cast<std::size_t>(i)];
  TrackPoint p;
  p.segment = i;
  p.grade = g.grade;
  p.theta_rad = g.theta_rad;
  p.sin_theta = g.sin_theta;
  p.cos_theta = g.cos_theta;
  const double u = s_m - g.s0_m;
  const bool before = s_m < s_begin_m_;
  const bool after = s_m > s_end_m_;
  if (before || after) {
    // The continuing tangent: end heading, no curvature, no cant.
    p.psi_rad = before ? g.psi0_rad : psi_end_rad_;
    p.z_m = before ? g.z0_m - g.sin_theta * u : r_end_m_.z() - g.sin_theta * (s_m - s_end_m_);
    return p;
  }
  p.z_m = g.z0_m - g.sin_theta * u;
  if (g.type != TrackSegmentType::kSpiral) {
    p.psi_rad = g.psi0_rad + g.kappa0_1pm * u;
    p.curvature_1pm = g.kappa0_1pm;
    p.superelevation_m = g.e0_m;
    p.phi_rad = g.phi_rad;
    p.sin_phi = g.sin_phi;
    p.cos_phi = g.cos_phi;
    return p;
  }
  p.curvature_1pm = g.kappa0_1pm + g.dkappa_ds_1pm2 * u;
  p.dcurvature_ds_1pm2 = g.dkappa_ds_1pm2;
  p.psi_rad = g.psi0_rad + u * (g.kappa0_1pm + 0.5 * g.dkappa_ds_1pm2 * u);
  p.superelevation_m = g.e0_m + g.de_ds * u;
  p.sin_phi = p.superelevation_m / params_.gauge_m;
  p.cos_phi = std::sqrt(1.0 - p.sin_phi * p.sin_phi);
  p.phi_rad = std::asin(p.sin_phi);
  // phi = asin(e / g): phi' = e' / (g cos phi); with e'' = 0,
  // phi'' = e' sin(phi) phi' / (g cos^2 phi) = tan(phi) phi'^2.
  p.dphi_ds_1pm = g.de_ds / (params_.gauge_m * p.cos_phi);
  p.d2phi_ds2_1pm2 = p.sin_phi / p.cos_phi * p.dphi_ds_1pm * p.dphi_ds_1pm;
  return p;
}

Eigen::Vector3d Track::Position(double s_m, int* hint) const noexcept {
  const int i = Find(s_m, hint);
  const Segment& g = seg_[static_cast<std::size_t>(i)];
  const bool before = s_m < s_begin_m_;
  const bool after = s_m > s_end_m_;
  if (before || after) {
    const double psi = before ? g.psi0_rad : psi_end_rad_;
    const double u = before ? s_m - s_begin_m_ : s_m - s_end_m_;
    const Eigen::Vector3d t(g.cos_theta * std::cos(psi), g.cos_theta * std::sin(psi), -g.sin_theta);
    return (before ? g.r0_m : r_end_m_) + u * t;
  }
  return g.r0_m + Offset(g, s_m - g.s0_m);
}

Eigen::Matrix3d Track::Orientation(const TrackPoint& p) noexcept {
  const double cps = std::cos(p.psi_rad), sps = std::sin(p.psi_rad);
  const double ct = p.cos_theta, st = p.sin_theta;
  const double cph = p.cos_phi, sph = p.sin_phi;
  Eigen::Matrix3d rz, ry, rx;
  rz << cps, -sps, 0.0, sps, cps, 0.0, 0.0, 0.0, 1.0;
  ry << ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct;
  rx << 1.0, 0.0, 0.0, 0.0, cph, -sph, 0.0, sph, cph;
  return rz * ry * rx;
}

}  // namespace brake_hil::models
