// Linear running stability (hunting) of the vehicle on straight track (docs/vehicle.md,
// "Running stability").
//
// The model is linearised about centred free rolling at speed V on straight, level track
// (speed held, running resistance off, no torque): x' = A (x - x0), A by central differences
// of VehicleModel::Derivatives over every state except position, speed and the wheel angles
// (their rates are not zero at the equilibrium). Each eigenvalue lambda = sigma + i omega of A
// is one mode; its damping ratio is zeta = -sigma / |lambda| (1 for a real, decaying mode).
// Hunting is a lateral/yaw mode whose damping ratio falls through zero as V rises; the
// critical speed is the lowest speed at which the least damped mode has sigma >= 0.
#pragma once

#include <complex>
#include <vector>

#include "railtwin/vehicle/model.h"

namespace railtwin::vehicle {

struct Mode {
  std::complex<double> eigenvalue;  ///< lambda [1/s]
  double frequency_Hz = 0.0;        ///< |Im lambda| / 2 pi [Hz]
  double damping_ratio = 1.0;       ///< -Re lambda / |lambda| [-]
  /// Share of the eigenvector's magnitude in the lateral and yaw states of wheelsets and
  /// frames (displacements scaled by 1 m and 1 rad, rates divided by |lambda|) [-], in [0, 1].
  double lateral_share = 0.0;
};

struct StabilityResult {
  double speed_mps = 0.0;
  std::vector<Mode> modes;           ///< every eigenvalue with Im >= 0, least damped first
  double max_real_1ps = 0.0;         ///< largest Re lambda over all modes [1/s]
  double min_lateral_damping = 1.0;  ///< smallest damping ratio of the lateral/yaw modes [-]
};

/// Eigenvalues of the model linearised about centred free rolling at speed_mps (> 0) on
/// straight track with the given rail condition. options: model options (hold_speed and
/// running resistance are forced as above). Throws std::invalid_argument for a bad speed.
StabilityResult LinearStability(const VehicleParams& params, double speed_mps,
                                const contact::PolachParameters& rail, ModelOptions options = {});

/// Lowest speed in [v_min, v_max] at which a lateral/yaw mode has Re lambda >= 0, located on a
/// grid of step_mps and refined by bisection to 0.01 m/s; +infinity when the vehicle is stable
/// over the whole range. Throws std::invalid_argument for a bad range.
double CriticalSpeed(const VehicleParams& params, const contact::PolachParameters& rail,
                     double v_min_mps, double v_max_mps, double step_mps,
                     ModelOptions options = {});

}  // namespace railtwin::vehicle
