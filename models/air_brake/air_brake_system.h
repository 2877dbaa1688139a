#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "models/brake_pipe/brake_pipe.h"
#include "models/ccu/ccu.h"
#include "models/valve_26c/valve_26c.h"

namespace brake_hil::models {

/// Parameters of the coupled air brake: one 26C valve at the head, one brake pipe, one CCU per
/// car attached at a pipe node.
struct AirBrakeParams {
  BrakePipeParams pipe;
  Valve26cParams valve;
  std::vector<CcuParams> cars;  ///< car 1 first
  std::vector<int> car_node;    ///< pipe node of each car's branch pipe
  double step_s{1e-3};
};

enum class StepStatus : std::uint8_t { kOk = 0, kNonFinite = 1 };

/// The coupled valve + pipe + CCU system and its one fixed-step integrator.
///
/// State vector x = [p (n nodes), q (n nodes), P_eq, (aux, er, bc, qac, qs) per car]: absolute
/// pressures in Pa (q in Pa m/s), except each cylinder, which is integrated as its air mass in
/// kg: its volume changes with piston travel, so its pressure rate jumps when the piston starts
/// or stops, and a fixed step across that kink would create or destroy air; a mass state keeps
/// every transfer exactly conservative (the pressure is recovered with Ccu::CylinderPressure).
/// Each Step():
///  1. discrete update: every CCU's mode from the state at t_k (valve logic with hysteresis);
///  2. continuous update: three-stage strong-stability-preserving Runge-Kutta (Shu-Osher
///     SSP-RK3) on the whole coupled state. RK3 is chosen because its stability region covers
///     the imaginary axis up to |z| = sqrt(3) with a little damping there: the Galerkin pipe
///     operator has (nearly) imaginary eigenvalues, on which explicit Euler and RK2 grow.
///  3. t_{k+1} = t0 + (k + 1) dt (never a running sum).
/// All storage is sized by the constructor; Step() allocates nothing and is deterministic.
class AirBrakeSystem {
 public:
  /// Validates and builds everything; throws std::invalid_argument on bad parameters.
  explicit AirBrakeSystem(const AirBrakeParams& params, double t0_s = 0.0);

  /// Fully charged, released train at the valve's feed pressure, handle in release.
  void SetCharged();

  void set_handle(const HandleCommand& cmd) { handle_ = cmd; }
  const HandleCommand& handle() const { return handle_; }

  StepStatus Step() noexcept;

  // --- State access -------------------------------------------------------------------------
  std::int64_t step_count() const { return step_count_; }
  double time_s() const { return t0_s_ + static_cast<double>(step_count_) * dt_s_; }
  double step_s() const { return dt_s_; }
  int num_cars() const { return static_cast<int>(ccus_.size()); }
  int num_nodes() const { return n_; }
  const BrakePipe& pipe() const { return pipe_; }
  const Valve26c& valve() const { return valve_; }
  const Ccu& ccu(int car) const { return ccus_[car]; }
  int car_node(int car) const { return car_node_[car]; }

  const double* p_pa() const { return x_.data(); }
  const double* q() const { return x_.data() + n_; }
  double er_pa() const { return x_[2 * n_]; }
  double bp_head_pa() const { return x_[0]; }
  double bp_car_pa(int car) const { return x_[car_node_[car]]; }
  CcuState car_state(int car) const;
  const CcuDiscreteState& car_discrete(int car) const { return discrete_[car]; }

  /// Valve outputs (flows, relay and cut-off state) at the current state and handle.
  Valve26cOutputs ValveOutputs() const noexcept;
  /// Total air mass in pipe + CCUs + ER, kg (diagnostic; the valve's MR is a source).
  double TotalMassKg() const noexcept;

  const Eigen::VectorXd& state() const { return x_; }
  Eigen::VectorXd& mutable_state() { return x_; }

 private:
  void Derivatives(const Eigen::VectorXd& x, Eigen::VectorXd* xdot) noexcept;

  BrakePipe pipe_;
  Valve26c valve_;
  std::vector<Ccu> ccus_;
  std::vector<int> car_node_;
  std::vector<CcuDiscreteState> discrete_;
  int n_{0};
  double dt_s_{1e-3};
  double t0_s_{0.0};
  std::int64_t step_count_{0};
  HandleCommand handle_{};
  // Integrator storage (sized once).
  Eigen::VectorXd x_, x1_, k_;
  std::vector<double> node_outflow_kg_s_;
  BrakePipe::Workspace ws_;
  Valve26cOutputs valve_out_{};
};

}  // namespace brake_hil::models
