// Straight-track checks: closed-form acceleration, momentum and energy balance, adhesion bound,
// zero-order hold and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "railtwin/vehicle/sensors.h"
#include "railtwin/vehicle/simulator.h"

namespace rv = railtwin::vehicle;
namespace rc = railtwin::contact;
using SI = rv::StateIndex;

namespace {

rv::VehicleModel StraightModel(const rc::PolachParameters& params, rv::VehicleParams p,
                               rv::ModelOptions opt) {
  rv::RailConditionZone z;
  z.name = "test";
  z.params = params;
  return rv::VehicleModel(std::move(p), rv::Track({rv::TrackSegment{}}), rv::RailCondition(z, {}),
                          opt);
}

rv::VehicleParams Lossless() {
  auto p = rv::Re460();
  p.drive.gear_efficiency = 1.0;
  return p;
}

}  // namespace

// Constant torque on constant friction without resistance: after the drive transient the
// vehicle accelerates at a = 4 T / (r0 (m + 4 J (1 + s) / r0^2)), the closed form of
// m dV/dt = 4 F, J d(omega)/dt = T - r0 F with omega r0 = V (1 + s), s constant.
TEST(Straight, ConstantTorqueMatchesClosedForm) {
  rv::ModelOptions opt;
  opt.running_resistance = false;
  const auto p = Lossless();
  auto model = StraightModel(rc::PolachParameters::ConstantFriction(0.3), p, opt);
  const double v0 = 15.0;
  rv::Simulator sim(model, model.InitialState(v0), 0.0);
  const double torque = 20000.0;  // 36 kN per axle, well below 0.3 Q
  const rv::AxleTorques t{torque, torque, torque, torque};
  ASSERT_TRUE(sim.Step(t, 3.0).ok);
  const double v3 = sim.State()[SI::kSpeed];
  const double w3 = sim.State()[SI::WheelSpeed(0)];
  ASSERT_TRUE(sim.Step(t, 5.0).ok);
  const double v8 = sim.State()[SI::kSpeed];
  const double r0 = p.contact.wheel_radius_m;
  const double s = w3 * r0 / v3 - 1.0;
  EXPECT_GT(s, 0.0);
  EXPECT_LT(s, 0.01);
  const double a = 4.0 * torque /
                   (r0 * (p.total_mass_kg + 4.0 * p.drive.RigidInertia() * (1.0 + s) / (r0 * r0)));
  EXPECT_NEAR((v8 - v3) / 5.0, a, 1e-4 * a);
}

// Momentum: m V + sum (J_w w_w + J_r w_r) / r0 grows exactly by 4 T t / r0 (no resistance,
// lossless gear, wheelsets centred). Energy: the motor work equals kinetic + spring energy plus
// the creep, shaft-damper and resistance dissipation (to 2e-4 of the work; the creep
// dissipation alone is more than ten times that).
TEST(Straight, MomentumAndEnergyBalanceClose) {
  rv::ModelOptions opt;
  opt.running_resistance = true;
  auto p = Lossless();
  auto model = StraightModel(rc::NamedParameterSet("dry"), p, opt);
  // Tight tolerance: the balances must close to the integration error.
  rv::SolverOptions so;
  so.rel_tol = 1e-8;
  rv::Simulator sim(model, model.InitialState(10.0), 0.0, so);
  const double r0 = p.contact.wheel_radius_m;
  const double jw = p.drive.wheelset_inertia_kgm2;
  const double jr = p.drive.RotorInertiaAtAxle();
  auto momentum = [&](std::span<const double> x) {
    double m = p.total_mass_kg * x[SI::kSpeed];
    for (int k = 0; k < rv::kAxles; ++k)
      m += (jw * x[SI::WheelSpeed(k)] + jr * x[SI::RotorSpeed(k)]) / r0;
    return m;
  };
  auto energy = [&](std::span<const double> x) {
    double e = 0.5 * p.total_mass_kg * x[SI::kSpeed] * x[SI::kSpeed];
    for (int k = 0; k < rv::kAxles; ++k) {
      e += 0.5 * jw * x[SI::WheelSpeed(k)] * x[SI::WheelSpeed(k)] +
           0.5 * jr * x[SI::RotorSpeed(k)] * x[SI::RotorSpeed(k)] +
           0.5 * p.drive.torsion_stiffness_Nmprad * x[SI::Twist(k)] * x[SI::Twist(k)];
    }
    return e;
  };
  const double p0 = momentum(sim.State());
  const double e0 = energy(sim.State());
  double work = 0.0, dissipated = 0.0, impulse_res = 0.0, torque_impulse = 0.0;
  const double dt = 1e-3;
  auto power = [&](const rv::ModelDiagnostics& d, std::span<const double> x, double* in,
                   double* loss) {
    *in = 0.0;
    *loss = d.resistance_N * x[SI::kSpeed];
    const double v = x[SI::kSpeed];
    for (int k = 0; k < rv::kAxles; ++k) {
      *in += d.applied_torque_Nm[k] * x[SI::RotorSpeed(k)];
      const double rel = x[SI::RotorSpeed(k)] - x[SI::WheelSpeed(k)];
      *loss += p.drive.torsion_damping_Nmsprad * rel * rel;
      for (int side = 0; side < 2; ++side) {
        const auto& w = d.wheels[2 * k + side];
        *loss += w.force.fx_N * w.creep.sx * v;  // slip power F_x (omega r - V)
      }
    }
  };
  double t = 0.0;
  auto torque_at = [](double time) { return 30000.0 * std::min(1.0, time / 2.0); };
  double pin_prev = 0.0, ploss_prev = 0.0, res_prev = 0.0;
  {
    auto d = sim.Diagnose();
    power(d, sim.State(), &pin_prev, &ploss_prev);
    res_prev = d.resistance_N;
  }
  for (int i = 0; i < 5000; ++i) {
    const double tq = torque_at(t + 0.5 * dt);
    ASSERT_TRUE(sim.Step({tq, tq, tq, tq}, dt).ok);
    t += dt;
    const auto d = sim.Diagnose();
    double pin = 0.0, ploss = 0.0;
    power(d, sim.State(), &pin, &ploss);
    // Torque is constant within a step; the rotor speed varies: trapezoid on the product.
    work += 0.5 * dt * (pin + pin_prev);
    dissipated += 0.5 * dt * (ploss + ploss_prev);
    impulse_res += 0.5 * dt * (d.resistance_N + res_prev);
    torque_impulse += 4.0 * tq * dt / r0;
    pin_prev = pin;
    ploss_prev = ploss;
    res_prev = d.resistance_N;
  }
  const double dp = momentum(sim.State()) - p0;
  EXPECT_NEAR(dp, torque_impulse - impulse_res, 5e-5 * torque_impulse);
  const double de = energy(sim.State()) - e0;
  EXPECT_GT(work, 1e6);
  EXPECT_NEAR(work, de + dissipated, 2e-4 * work);
}

// Torque ramp to twice the adhesion limit on wet rail: the longitudinal force of every wheel
// stays below the available adhesion mu_max Q, and reaches it.
TEST(Straight, TractiveForceNeverExceedsAvailableAdhesion) {
  rv::ModelOptions opt;
  auto model = StraightModel(rc::NamedParameterSet("wet"), rv::Re460(), opt);
  rv::Simulator sim(model, model.InitialState(10.0), 0.0);
  const double q = rv::Re460().StaticWheelLoad();
  double peak_ratio = 0.0;
  const rv::TorqueFunction ramp = [&](double t, std::span<const double>) {
    const double tq = 2.0 * 0.3 * 2.0 * q * 0.55 * std::min(1.0, t / 4.0);
    return rv::AxleTorques{tq, tq, tq, tq};
  };
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(sim.Advance(ramp, 0.05).ok);
    const auto d = sim.Diagnose();
    for (const auto& w : d.wheels) {
      const auto opt_mu = model.AvailableAdhesion(w, sim.State()[SI::kSpeed]);
      const double ratio = w.force.fx_N / (opt_mu.mu_max * w.load_N);
      EXPECT_LE(ratio, 1.0 + 1e-6) << "t = " << sim.Time();
      peak_ratio = std::max(peak_ratio, ratio);
    }
  }
  EXPECT_GT(peak_ratio, 0.97);
  // Beyond the limit the wheelsets spin up: creepage far beyond the optimum.
  const double sx = sim.State()[SI::WheelSpeed(0)] * 0.55 / sim.State()[SI::kSpeed] - 1.0;
  EXPECT_GT(sx, 0.05);
}

TEST(Straight, BitIdenticalRepeatedRuns) {
  auto run = []() {
    auto model = StraightModel(rc::NamedParameterSet("wet"), rv::Re460(), rv::ModelOptions{});
    rv::Simulator sim(model, model.InitialState(12.0), 0.0);
    rv::SensorModel sensors(rv::SensorParams{}, rv::Re460());
    std::vector<double> out;
    for (int i = 0; i < 300; ++i) {
      const double tq = 100.0 * i;
      const rv::AxleTorques t{tq, tq, 0.9 * tq, tq};
      EXPECT_TRUE(sim.Step(t, 1e-3).ok);
      out.insert(out.end(), sim.State().begin(), sim.State().end());
      const auto r = sensors.Sample(sim.Time(), sim.State(), t);
      out.insert(out.end(), r.axle_speed_radps.begin(), r.axle_speed_radps.end());
      out.insert(out.end(), r.torque_Nm.begin(), r.torque_Nm.end());
      out.push_back(*r.reference_speed_mps);
    }
    return out;
  };
  const auto a = run();
  const auto b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

// The zero-order hold stops at the communication instants: a constant torque gives the same
// trajectory in many short steps as in one long one.
TEST(Straight, StepsAgreeWithOneLongStep) {
  auto model = StraightModel(rc::NamedParameterSet("dry"), rv::Re460(), rv::ModelOptions{});
  rv::SolverOptions so;
  so.rel_tol = 1e-9;
  so.abs_tol_scale = 1e-3;
  rv::Simulator a(model, model.InitialState(20.0), 0.0, so);
  rv::Simulator b(model, model.InitialState(20.0), 0.0, so);
  const rv::AxleTorques t{25000, 25000, 25000, 25000};
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(a.Step(t, 1e-3).ok);
  ASSERT_TRUE(b.Step(t, 1.0).ok);
  EXPECT_NEAR(a.Time(), 1.0, 1e-12);
  const auto out = a.Outputs();
  EXPECT_DOUBLE_EQ(out.speed_mps, a.State()[SI::kSpeed]);
  EXPECT_DOUBLE_EQ(out.rotor_speed_radps[0],
                   rv::Re460().drive.gear_ratio * a.State()[SI::RotorSpeed(0)]);
  EXPECT_NEAR(out.shaft_torque_Nm[0], a.Diagnose().shaft_torque_Nm[0], 1e-9);
  EXPECT_NEAR(a.State()[SI::kSpeed], b.State()[SI::kSpeed], 1e-7);
  EXPECT_NEAR(a.State()[SI::WheelSpeed(0)], b.State()[SI::WheelSpeed(0)], 1e-6);
}

TEST(Simulator, InvalidInputThrows) {
  auto model = StraightModel(rc::NamedParameterSet("dry"), rv::Re460(), rv::ModelOptions{});
  EXPECT_THROW(rv::Simulator(model, std::vector<double>(3, 0.0)), std::invalid_argument);
  rv::Simulator sim(model, model.InitialState(10.0));
  EXPECT_THROW(sim.Step({0, 0, 0, 0}, -1.0), std::invalid_argument);
  EXPECT_THROW(sim.Step({std::nan(""), 0, 0, 0}, 1e-3), std::invalid_argument);
}

// Axle drive dynamics: a torque step excites the torsional mode of rotor against wheelset.
// The creep forces act on the wheelset like a very stiff damper (2 r^2 G a b C11 / V), so the
// mode approaches the clamped-wheelset limit f = sqrt(k / (J_r i^2)) / 2 pi, and it decays.
TEST(Straight, TorsionalModeAtClampedWheelsetFrequency) {
  rv::ModelOptions opt;
  opt.hold_speed = true;
  const auto p = rv::Re460();
  auto model = StraightModel(rc::NamedParameterSet("dry"), p, opt);
  rv::Simulator sim(model, model.InitialState(20.0), 0.0);
  const rv::AxleTorques t{10000, 10000, 10000, 10000};
  std::vector<double> twist;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(sim.Step(t, 1e-3).ok);
    twist.push_back(sim.State()[SI::Twist(0)]);
  }
  const double mean = twist.back();
  int crossings = 0;
  double first_t = -1.0, last_t = 0.0;
  for (std::size_t i = 1; i < twist.size(); ++i) {
    if ((twist[i - 1] - mean) * (twist[i] - mean) < 0.0) {
      const double tc = 1e-3 * (static_cast<double>(i) - 0.5);
      if (first_t < 0.0) first_t = tc;
      last_t = tc;
      ++crossings;
    }
  }
  ASSERT_GT(crossings, 6);
  const double f = 0.5 * (crossings - 1) / (last_t - first_t);
  const double f_clamped =
      std::sqrt(p.drive.torsion_stiffness_Nmprad / p.drive.RotorInertiaAtAxle()) /
      (2.0 * std::numbers::pi);
  EXPECT_NEAR(f, f_clamped, 0.05 * f_clamped);
  EXPECT_LT(f, p.drive.TorsionFrequencyHz());
  // Decay: the late swing is smaller than the first one.
  double early = 0.0, late = 0.0;
  for (std::size_t i = 0; i < 100; ++i) early = std::max(early, std::abs(twist[i] - mean));
  for (std::size_t i = 900; i < 1000; ++i) late = std::max(late, std::abs(twist[i] - mean));
  EXPECT_LT(late, 0.5 * early);
}

// Rail condition changing in time (rain from t = 120 s): same state, the contact uses the wet
// set after the change, and the available adhesion drops.
TEST(Straight, RailConditionChangesInTime) {
  rv::RailConditionZone dry;
  rv::RailConditionZone rain;
  rain.name = "rain";
  rain.params = rc::NamedParameterSet("wet");
  rain.from_s = 120.0;
  rv::VehicleModel model(rv::Re460(), rv::Track({rv::TrackSegment{}}),
                         rv::RailCondition(dry, {rain}));
  auto x = model.InitialState(20.0);
  for (int k = 0; k < rv::kAxles; ++k) x[SI::WheelSpeed(k)] *= 1.01;  // 1 % creep
  std::vector<double> dx(rv::kStateSize);
  rv::ModelDiagnostics before, after;
  model.Derivatives(119.9, x, {}, dx, &before);
  model.Derivatives(120.1, x, {}, dx, &after);
  EXPECT_EQ(before.wheels[0].zone, 0);
  EXPECT_EQ(after.wheels[0].zone, 1);
  EXPECT_LT(after.tractive_force_N, 0.8 * before.tractive_force_N);
  const double mu_dry = model.AvailableAdhesion(before.wheels[0], 20.0).mu_max;
  const double mu_wet = model.AvailableAdhesion(after.wheels[0], 20.0).mu_max;
  EXPECT_LT(mu_wet, 0.8 * mu_dry);
}
