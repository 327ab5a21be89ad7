// Time integration of VehicleModel with SUNDIALS CVODE (docs/vehicle.md, "Integration").
//
// BDF with a dense direct linear solver (Eigen LU by default, see LinearSolverKind) and a
// difference-quotient Jacobian: the creep forces make the wheelset equations stiff (time
// constants m V / (G a b C) of a few ms at low speed, far below the step the smooth motion
// allows), which rules out Adams and explicit methods.
// Fixed communication step: Step() holds the torques constant over [t, t + dt] (zero-order
// hold) and stops the integrator exactly at t + dt; the integrator history is kept across
// steps (no re-initialisation). The held torque enters only the rotor equation, linearly, so
// its integral is taken out of the integrated rotor speeds and twists (SolverOptions::
// hold_offsets): a new torque is then no jump in the derivative the integrator sees, and the
// BDF step is not cut back at every step boundary. Advance() takes a torque
// function of time evaluated inside the right-hand side (built-in profiles), so the integrator
// is not forced to stop at every output instant. Same inputs give bit-identical outputs.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "railtwin/vehicle/model.h"

namespace railtwin::vehicle {

/// Direct solver for the Newton systems (I - gamma J) dx = r of the BDF corrector.
enum class LinearSolverKind {
  /// SUNDIALS' dense LU (SUNLinSol_Dense): unblocked, column by column.
  kSundialsDense,
  /// Eigen's partial-pivoting LU on the fixed-size 42 x 42 matrix (the same factorisation,
  /// blocked and vectorised), with the difference-quotient Jacobian and I - gamma J formed by
  /// the simulator with CVODE's own algorithm: a 1 ms lock-step step costs about half.
  kEigenDense,
};

struct SolverOptions {
  double rel_tol = 1e-6;             ///< CVODE relative tolerance [-], > 0
  double abs_tol_scale = 1.0;        ///< multiplies the per-state absolute tolerances, > 0
  double max_step_s = 0.05;          ///< largest internal step [s], > 0
  long max_steps_per_call = 200000;  ///< CVODE mxstep, > 0
  long lsetup_frequency = 20;        ///< steps between Newton matrix updates (msbp), > 0
  long jac_eval_frequency = 100;     ///< steps between Jacobian evaluations (msbj), > 0
  int max_order = 5;                 ///< largest BDF order, 1..5
  /// Newton matrix update when the ratio gamma / gamma_last of the step-size factor in
  /// I - gamma J moves by more than this (CVodeSetDeltaGammaMaxLSetup), >= 0.
  /// 1.0 rather than CVODE's 0.2: in lock-step runs every step-size change at a stop time
  /// otherwise forces a new LU (docs/vehicle.md, "Integration").
  double lsetup_delta_gamma_max = 1.0;
  /// The step size is kept while the ratio eta = h_new / h the error test proposes lies in
  /// (eta_min, eta_max) (CVodeSetEtaFixedStepBounds); 0 <= eta_min < 1 <= eta_max.
  /// eta_max 1.2 rather than CVODE's 1.5: the step grows sooner after the short steps that
  /// follow an input change or a stop time (fewer steps when the torque changes every
  /// step and in Advance runs).
  double fixed_step_eta_min = 0.0;
  double fixed_step_eta_max = 1.2;
  LinearSolverKind linear_solver = LinearSolverKind::kEigenDense;  ///< a listed value
  /// Step(): integrate the held torques' part of the rotor speeds and twists in closed form
  /// (offsets phi, psi; docs/vehicle.md, "Integration"), so that a new torque at a step boundary
  /// is no jump in any derivative CVODE sees. The same equations; false integrates the rotor
  /// equation with the jump (about 4 times the internal steps when the torque changes every
  /// step, and less accurate).
  bool hold_offsets = true;
  void Validate() const;
};

struct StepResult {
  bool ok = true;
  int cvode_flag = 0;   ///< CVODE return flag (0 on success)
  std::string message;  ///< empty when ok
};

struct SolverStats {
  long steps = 0;
  long rhs_evals = 0;
  long jac_evals = 0;
  long lin_setups = 0;
  long err_test_fails = 0;
  long nonlin_conv_fails = 0;
  long restarts = 0;  ///< integrator restarts: a new epoch of the hold offsets, Step after Advance
};

/// What a lock-step service publishes after each step (true values; see sensors.h for the
/// measured ones).
struct VehicleOutputs {
  double time_s = 0.0;
  double position_m = 0.0;
  double speed_mps = 0.0;
  std::array<double, kAxles> wheel_speed_radps{};
  std::array<double, kAxles> rotor_speed_radps{};  ///< rotor side (i * axle-referred)
  std::array<double, kAxles> shaft_torque_Nm{};    ///< elastic connection torque
};

/// Torque as a function of time and state (a built-in profile or a controller law).
using TorqueFunction = std::function<AxleTorques(double time_s, std::span<const double> state)>;

class Simulator {
 public:
  /// state0 must have kStateSize finite entries (std::invalid_argument otherwise).
  Simulator(VehicleModel model, std::vector<double> state0, double time0_s = 0.0,
            SolverOptions options = {});
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Integrate over dt_s (> 0) with the torques held constant; stops exactly at t + dt.
  StepResult Step(const AxleTorques& torque_Nm, double dt_s);
  /// Integrate over dt_s with torque = f(t, x) inside the right-hand side.
  StepResult Advance(const TorqueFunction& f, double dt_s);

  double Time() const;
  VehicleOutputs Outputs() const;
  std::span<const double> State() const;
  /// Contacts, loads and forces at the current state with the last torques.
  ModelDiagnostics Diagnose() const;
  const VehicleModel& Model() const;
  SolverStats Stats() const;

 private:
  struct Impl;
  StepResult RunTo(double tout_s, bool stop);
  void Restart();
  std::unique_ptr<Impl> impl_;
};

}  // namespace railtwin::vehicle
