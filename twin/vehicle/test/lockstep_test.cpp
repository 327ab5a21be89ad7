// Lock-step load: 1 ms zero-order-hold steps with a torque that changes every step (ramp, the
// adaptive controller's 12 Hz test signal, noise), checked against a tight-tolerance reference;
// solver option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "railtwin/vehicle/simulator.h"

namespace rv = railtwin::vehicle;

namespace {

rv::VehicleModel DryStraight600t() {
  auto p = rv::Re460();
  p.trailing_mass_kg = 600000.0;
  return rv::VehicleModel(p, rv::Track({rv::TrackSegment{}}), rv::RailCondition());
}

struct Trace {
  std::vector<double> speed_mps, wheel_radps, shaft_Nm;
  rv::SolverStats stats;
};

// 2 s from 5 m/s: per axle ramp to 30 kN m in 2 s (about 60 % of the dry adhesion limit),
// +-864 N m at 12 Hz (180 N m at the motor), uniform noise +-25 N m, new every 1 ms step.
Trace RunLockStep(const rv::SolverOptions& so) {
  const auto model = DryStraight600t();
  rv::Simulator sim(model, model.InitialState(5.0), 0.0, so);
  std::mt19937_64 rng(7);
  Trace tr;
  for (int i = 0; i < 2000; ++i) {
    const double t = 1e-3 * i;
    rv::AxleTorques tq;
    for (auto& v : tq) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      v = 30000.0 * std::min(1.0, t / 2.0) + 864.0 * std::sin(2.0 * std::numbers::pi * 12.0 * t) +
          50.0 * (u - 0.5);
    }
    const auto r = sim.Step(tq, 1e-3);
    EXPECT_TRUE(r.ok) << r.message;
    if (!r.ok) break;
    const auto o = sim.Outputs();
    tr.speed_mps.push_back(o.speed_mps);
    for (int k = 0; k < rv::kAxles; ++k) {
      tr.wheel_radps.push_back(o.wheel_speed_radps[k]);
      tr.shaft_Nm.push_back(o.shaft_torque_Nm[k]);
    }
  }
  tr.stats = sim.Stats();
  return tr;
}

double MaxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

}  // namespace

// Against a rel_tol 1e-9 reference, at the default rel_tol 1e-6: the defaults (hold offsets,
// Eigen LU, Newton matrix kept for gamma changes up to 100 %, step grown from a ratio of 1.2),
// the same without the hold offsets, and the settings before both (SUNDIALS dense LU, 20 %, 1.5).
// Measured: with the offsets speed 2.1e-6 m/s, wheel speed 2.2e-4 rad/s, shaft torque 14 N m
// (of a 30 kN m mean) and 1.4 CVODE steps per 1 ms step; without them 3.8e-5 m/s, 3.7e-4 rad/s,
// 93 N m and 5.2 steps; the earlier settings 4.2e-5 m/s, 4.7e-4 rad/s, 117 N m. Two 1e-9
// references, one with and one without the offsets, agree to 3.5e-7 m/s, 2.8e-6 rad/s and
// 1.4 N m, so the gain is accuracy, not a different reference.
TEST(LockStep, ZeroOrderHoldFollowsTightReference) {
  rv::SolverOptions tight;
  tight.rel_tol = 1e-9;
  tight.abs_tol_scale = 1e-2;
  const Trace ref = RunLockStep(tight);
  rv::SolverOptions no_offsets;
  no_offsets.hold_offsets = false;
  rv::SolverOptions previous = no_offsets;
  previous.linear_solver = rv::LinearSolverKind::kSundialsDense;
  previous.lsetup_delta_gamma_max = 0.2;
  previous.fixed_step_eta_max = 1.5;
  const Trace def = RunLockStep(rv::SolverOptions{});
  const Trace jump = RunLockStep(no_offsets);
  const Trace old = RunLockStep(previous);
  ASSERT_EQ(ref.speed_mps.size(), 2000u);
  for (const Trace* tr : {&def, &jump, &old}) {
    EXPECT_LT(MaxDiff(tr->speed_mps, ref.speed_mps), 1e-4);
    EXPECT_LT(MaxDiff(tr->wheel_radps, ref.wheel_radps), 2e-3);
    EXPECT_LT(MaxDiff(tr->shaft_Nm, ref.shaft_Nm), 250.0);
  }
  // The offsets: more accurate with far fewer steps.
  EXPECT_LT(MaxDiff(def.speed_mps, ref.speed_mps), 0.2 * MaxDiff(jump.speed_mps, ref.speed_mps));
  EXPECT_LT(MaxDiff(def.wheel_radps, ref.wheel_radps),
            0.9 * MaxDiff(jump.wheel_radps, ref.wheel_radps));
  EXPECT_LT(MaxDiff(def.shaft_Nm, ref.shaft_Nm), 0.3 * MaxDiff(jump.shaft_Nm, ref.shaft_Nm));
  EXPECT_LT(def.stats.steps, jump.stats.steps / 3);
  EXPECT_LT(def.stats.rhs_evals, jump.stats.rhs_evals / 3);
  // The solver settings: not less accurate (factor 1.5), far fewer Newton matrix factorisations.
  EXPECT_LT(MaxDiff(jump.speed_mps, ref.speed_mps), 1.5 * MaxDiff(old.speed_mps, ref.speed_mps));
  EXPECT_LT(MaxDiff(jump.wheel_radps, ref.wheel_radps),
            1.5 * MaxDiff(old.wheel_radps, ref.wheel_radps));
  EXPECT_LT(MaxDiff(jump.shaft_Nm, ref.shaft_Nm), 1.5 * MaxDiff(old.shaft_Nm, ref.shaft_Nm));
  EXPECT_LT(jump.stats.lin_setups, old.stats.lin_setups / 2);
  EXPECT_GT(def.stats.jac_evals, 0);
  for (const Trace* tr : {&def, &jump, &old})
    std::printf("speed %.2e m/s, wheel %.2e rad/s, shaft %.1f N m, %.2f steps %.2f LU per step\n",
                MaxDiff(tr->speed_mps, ref.speed_mps), MaxDiff(tr->wheel_radps, ref.wheel_radps),
                MaxDiff(tr->shaft_Nm, ref.shaft_Nm), tr->stats.steps / 2000.0,
                tr->stats.lin_setups / 2000.0);
}

// Restarts of the hold offsets (a torque far from the epoch's reference) keep the run on the
// tight reference, also around a switch to Advance and back, and the counters add up over
// restarts. Torque per axle: ramp to 20, 20, 16, 12 kN m in 1.5 s + 864 N m at 12 Hz; with
// `advance`, 20 kN m on every axle from Advance for 1.0-1.2 s (a jump of up to 9 kN m at each
// end, which rings in the lightly damped torsion mode).
TEST(LockStep, HoldOffsetsSurviveRestartsAndAdvance) {
  const auto model = DryStraight600t();
  auto run = [&](const rv::SolverOptions& so, bool with_advance, long* restarts) {
    rv::Simulator sim(model, model.InitialState(5.0), 0.0, so);
    const rv::TorqueFunction f = [](double, std::span<const double>) {
      return rv::AxleTorques{20000.0, 20000.0, 20000.0, 20000.0};
    };
    Trace tr;
    long last_steps = 0;
    for (int i = 0; i < 3000; ++i) {
      const double t = 1e-3 * i;
      const double tq = 20000.0 * std::min(1.0, t / 1.5) + 864.0 * std::sin(75.4 * t);
      const bool advance = with_advance && i >= 1000 && i < 1200;
      const auto r = advance ? sim.Advance(f, 1e-3) : sim.Step({tq, tq, 0.8 * tq, 0.6 * tq}, 1e-3);
      EXPECT_TRUE(r.ok) << r.message;
      // Every Step() ends on an internal step; Advance() may interpolate between them.
      const auto st = sim.Stats();
      if (advance)
        EXPECT_GE(st.steps, last_steps) << "step " << i;
      else
        EXPECT_GT(st.steps, last_steps) << "step " << i;
      last_steps = st.steps;
      const auto o = sim.Outputs();
      tr.speed_mps.push_back(o.speed_mps);
      for (int k = 0; k < rv::kAxles; ++k) {
        tr.wheel_radps.push_back(o.wheel_speed_radps[k]);
        tr.shaft_Nm.push_back(o.shaft_torque_Nm[k]);
      }
    }
    *restarts = sim.Stats().restarts;
    return tr;
  };
  rv::SolverOptions tight;
  tight.rel_tol = 1e-9;
  tight.abs_tol_scale = 1e-2;
  tight.hold_offsets = false;
  rv::SolverOptions no_offsets;
  no_offsets.hold_offsets = false;
  for (const bool with_advance : {false, true}) {
    SCOPED_TRACE(with_advance ? "with Advance" : "Step only");
    long ref_restarts = -1, restarts = -1, jump_restarts = -1;
    const Trace ref = run(tight, with_advance, &ref_restarts);
    const Trace def = run(rv::SolverOptions{}, with_advance, &restarts);
    const Trace jump = run(no_offsets, with_advance, &jump_restarts);
    EXPECT_EQ(ref_restarts, with_advance ? 1 : 0);
    // Step() after Advance() restarts in both forms (CVODE may have stepped past the output).
    EXPECT_EQ(jump_restarts, with_advance ? 1 : 0);
    // An epoch ends when an offset would pass 10 rad/s: about every 0.5 s here.
    EXPECT_GE(restarts, 4);
    EXPECT_LE(restarts, 12);
    // Measured, Step only: 2.2e-6 m/s, 1.2e-4 rad/s, 18 N m (without offsets 4.5e-5 m/s,
    // 5.3e-4 rad/s, 290 N m); with Advance 2.8e-6 m/s, 3.6e-4 rad/s, 22 N m (2.9e-5 m/s,
    // 2.4e-3 rad/s, 111 N m).
    EXPECT_LT(MaxDiff(def.speed_mps, ref.speed_mps), 1e-5);
    EXPECT_LT(MaxDiff(def.wheel_radps, ref.wheel_radps), with_advance ? 1e-3 : 5e-4);
    EXPECT_LT(MaxDiff(def.shaft_Nm, ref.shaft_Nm), 60.0);
    EXPECT_LT(MaxDiff(def.shaft_Nm, ref.shaft_Nm), 0.5 * MaxDiff(jump.shaft_Nm, ref.shaft_Nm));
    std::printf(
        "%s: restarts %ld; speed %.2e m/s, wheel %.2e rad/s, shaft %.1f N m; without "
        "offsets %.2e m/s, %.2e rad/s, %.1f N m\n",
        with_advance ? "with Advance" : "Step only", restarts,
        MaxDiff(def.speed_mps, ref.speed_mps), MaxDiff(def.wheel_radps, ref.wheel_radps),
        MaxDiff(def.shaft_Nm, ref.shaft_Nm), MaxDiff(jump.speed_mps, ref.speed_mps),
        MaxDiff(jump.wheel_radps, ref.wheel_radps), MaxDiff(jump.shaft_Nm, ref.shaft_Nm));
  }
}

// Every option of the integrator is checked, and the message names the field and the value.
TEST(Simulator, SolverOptionsValidateNamesField) {
  EXPECT_NO_THROW(rv::SolverOptions{}.Validate());
  auto expect_bad = [](rv::SolverOptions o, const std::string& field) {
    try {
      o.Validate();
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("solver." + field + " = "), std::string::npos)
          << e.what();
    }
  };
  rv::SolverOptions o;
  o.max_order = 0;
  expect_bad(o, "max_order");
  o = {};
  o.max_order = 6;
  expect_bad(o, "max_order");
  o = {};
  o.lsetup_delta_gamma_max = -0.1;
  expect_bad(o, "lsetup_delta_gamma_max");
  o = {};
  o.fixed_step_eta_min = 1.0;
  expect_bad(o, "fixed_step_eta_min");
  o = {};
  o.fixed_step_eta_max = 0.9;
  expect_bad(o, "fixed_step_eta_max");
  o = {};
  o.linear_solver = static_cast<rv::LinearSolverKind>(7);
  expect_bad(o, "linear_solver");
  o = {};
  o.lsetup_frequency = 0;
  expect_bad(o, "lsetup_frequency");
  // The constructor validates too.
  const auto model = DryStraight600t();
  rv::SolverOptions bad;
  bad.max_order = 9;
  EXPECT_THROW(rv::Simulator(model, model.InitialState(5.0), 0.0, bad), std::invalid_argument);
}

// Non-default integrator settings are applied and work (order 2, fixed-step bounds, SUNDIALS
// LU): the same run stays within the rel_tol 1e-6 accuracy of the defaults' run (measured:
// 7e-6 m/s, 5e-5 rad/s, 26 N m).
TEST(LockStep, OtherSolverSettingsAgree) {
  const Trace def = RunLockStep(rv::SolverOptions{});
  rv::SolverOptions o;
  o.max_order = 2;
  o.fixed_step_eta_min = 0.8;
  o.fixed_step_eta_max = 2.0;
  o.linear_solver = rv::LinearSolverKind::kSundialsDense;
  const Trace other = RunLockStep(o);
  EXPECT_LT(MaxDiff(other.speed_mps, def.speed_mps), 5e-5);
  EXPECT_LT(MaxDiff(other.wheel_radps, def.wheel_radps), 1e-3);
  EXPECT_LT(MaxDiff(other.shaft_Nm, def.shaft_Nm), 100.0);
  EXPECT_NE(other.stats.steps, def.stats.steps);  // the settings did take effect
}
