#pragma once

#include <cmath>

namespace brake_hil::models {

/// Series combination of two orifices (paper eqs 36, 37, 48): A = A1 A2 / sqrt(A1^2 + A2^2).
/// Returns 0 when either area is 0.
[[gnu::always_inline]] inline double SeriesArea(double a1_m2, double a2_m2) noexcept {
  if (a1_m2 <= 0.0 || a2_m2 <= 0.0) return 0.0;
  return a1_m2 * a2_m2 / std::sqrt(a1_m2 * a1_m2 + a2_m2 * a2_m2);
}

/// Pressure difference (Pa) below which the orifice law is replaced by its secant, so that the
/// flow is linear in dp near equalisation. Eq 35 has d(mdot)/d(dp) -> infinity at dp = 0, which
/// makes any explicit step chatter around equalisation; 50 Pa (0.007 psi) is far below every
/// valve threshold in the models (the smallest, the relay lap band, is ~440 Pa).
inline constexpr double kOrificeLinearBandPa = 50.0;

/// Mass flow through an orifice, kg/s, positive from p_up to p_down (paper eq 35):
///   mdot = 0.6 A P_d sqrt(|r^2 - 1| / (R T)) sign(r - 1),  r = P_u / P_d,
/// which is algebraically 0.6 A sign(P_u - P_d) sqrt(|P_u^2 - P_d^2| / (R T)). Valid for
/// subsonic and sonic flow alike (the paper's reason for choosing it). Pressures absolute, Pa;
/// `inv_rt` = 1 / (R_g Theta), kg/J (passed as a reciprocal: no division on the hot path).
[[gnu::always_inline]] inline double OrificeMassFlow(double area_m2, double p_up_pa,
                                                     double p_down_pa, double inv_rt) noexcept {
  const double dp = p_up_pa - p_down_pa;
  if (dp == 0.0) return 0.0;  // equalised chambers are common (charged train): skip the sqrt
  const double adp = std::fabs(dp);
  const double sum = p_up_pa + p_down_pa;
  if (adp >= kOrificeLinearBandPa) {
    const double s = 0.6 * area_m2 * std::sqrt(adp * sum * inv_rt);
    return dp > 0.0 ? s : -s;
  }
  // Secant through the value at the band edge: same flow at |dp| = band, linear inside.
  const double s_band = std::sqrt(kOrificeLinearBandPa * sum * inv_rt);
  return 0.6 * area_m2 * s_band * (dp * (1.0 / kOrificeLinearBandPa));
}

}  // namespace brake_hil::models
