// Synthetic axle measurements with a known truth, for tests of the estimator over DDS: rigid
// wheelsets J dω/dt = T − r F at a constant vehicle speed (a heavy train), F of both wheels by
// Polach's traction model on a named rail condition, the re460 estimator vehicle's wheel radius
// and axle inertia (explicit Euler at 0.1 ms). The torque rises until the creepage exceeds 1.4×
// the optimum, is then cut to 75 % and rises again: the traction keeps using the available
// adhesion, so an estimator sees the peak of the creep-force curve.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "railtwin/contact/polach.h"
#include "railtwin/estimator/vehicle.h"

namespace railtwin::test_support {

template <std::size_t kAxles>
struct SyntheticWheelsets {
  contact::PolachParameters rail;
  double mu_max = 0.0;                                    // truth at the speed [-]
  double creep_opt = 0.0;                                 // [-]
  std::vector<std::array<double, kAxles>> omega, torque;  // per sample instant [rad/s], [N m]
};

template <std::size_t kAxles>
SyntheticWheelsets<kAxles> SimulateRigidWheelsets(const std::string& rail, double speed_mps,
                                                  double sample_period_s, double duration_s) {
  const estimator::EstimatorVehicle v = estimator::VehiclePreset("re460");
  const contact::PreparedPatch patch = v.Patch();
  SyntheticWheelsets<kAxles> out;
  out.rail = contact::NamedParameterSet(rail);
  const auto opt = contact::FindAdhesionOptimum(patch, out.rail, speed_mps);
  out.mu_max = opt.mu_max;
  out.creep_opt = opt.creep_opt;
  const double r = v.wheel_radius_m;
  const double j = v.axle_inertia_kgm2;
  constexpr double kStep_s = 1e-4;
  const int substeps = static_cast<int>(std::lround(sample_period_s / kStep_s));
  std::array<double, kAxles> w{}, t{};
  for (std::size_t i = 0; i < kAxles; ++i) {
    w[i] = speed_mps / r;
    t[i] = 2000.0;
  }
  const int samples = static_cast<int>(std::lround(duration_s / sample_period_s));
  for (int k = 0; k < samples; ++k) {
    out.omega.push_back(w);
    out.torque.push_back(t);
    for (int n = 0; n < substeps; ++n) {
      for (std::size_t i = 0; i < kAxles; ++i) {
        contact::Creepage c;
        c.sx = (w[i] * r - speed_mps) / speed_mps;
        const double f = 2.0 * contact::PolachTraction(patch, out.rail, c, speed_mps).fx_N;
        w[i] += kStep_s * (t[i] - r * f) / j;
        if (c.sx > 1.4 * out.creep_opt) {
          t[i] *= 0.75;
        } else {
          t[i] += kStep_s * 12000.0 * (1.0 + 0.05 * static_cast<double>(i));
        }
      }
    }
  }
  return out;
}

}  // namespace railtwin::test_support
