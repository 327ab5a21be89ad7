// Common value types of the wheel-rail contact library.
//
// Sign convention (railtwin-wide, see docs/conventions.md): creepages are dimensionless,
// s_x = (omega*r - V)/V is positive in traction; spin phi is in 1/m. Every force this library
// returns points ALONG the creepage (positive s_x gives positive F_x, i.e. the force that
// accelerates the vehicle in traction). Kalker's and Polach's printed formulas give the force
// opposing the creep velocity; those are the negatives of what is returned here.
#pragma once

namespace railtwin::contact {

/// Kalker's creepage coefficients (dimensionless), Kalker 1990 table E.3.
struct KalkerCoefficients {
  double c11 = 0.0;  ///< longitudinal [-]
  double c22 = 0.0;  ///< lateral [-]
  double c23 = 0.0;  ///< lateral-spin coupling [-]
};

/// Magnitude limits of a contact (ContactPatch::Validate, SolveHertz): far outside them the
/// products of the theories overflow or underflow, and the value is a typing error.
inline constexpr double kMaxLoad_N = 1e8;           ///< normal load, (0, 1e8] N
inline constexpr double kMaxSemiAxis_m = 1.0;       ///< patch semi-axes, (0, 1] m
inline constexpr double kMinShearModulus_Pa = 1e6;  ///< shear modulus, [1e6, 1e13] Pa
inline constexpr double kMaxShearModulus_Pa = 1e13;

/// Elliptic Hertzian contact patch and its elastic properties.
struct ContactPatch {
  double load_N = 0.0;               ///< normal (wheel) load Q [N], in (0, kMaxLoad_N]
  double a_m = 0.0;                  ///< semi-axis along the rolling direction x [m], (0, 1]
  double b_m = 0.0;                  ///< lateral semi-axis y [m], (0, 1]
  double shear_modulus_Pa = 8.2e10;  ///< combined shear modulus G [Pa], [1e6, 1e13]
  double poisson = 0.28;             ///< Poisson's ratio nu [-], in [0, 0.5]

  /// Throws std::invalid_argument naming the field and value on a non-finite or
  /// out-of-range member.
  void Validate() const;
};

/// Creepages and spin of one contact.
struct Creepage {
  double sx = 0.0;        ///< longitudinal creepage [-], positive in traction
  double sy = 0.0;        ///< lateral creepage [-]
  double spin_1pm = 0.0;  ///< spin creepage phi [1/m]

  /// Throws std::invalid_argument on a non-finite member.
  void Validate() const;
};

/// Tangential creep force of one contact, along the creepage (see file comment).
struct CreepForce {
  double fx_N = 0.0;  ///< longitudinal force [N]
  double fy_N = 0.0;  ///< lateral force [N]
};

}  // namespace railtwin::contact
