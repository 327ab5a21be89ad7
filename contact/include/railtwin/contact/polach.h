// Polach's method for wheel-rail creep forces.
//
//  - Polach 1999 ("A fast wheel-rail forces calculation computer code", VSD Suppl. 33) with
//    spin: docs/physics.md, "Polach's method (1999), with spin", steps 1-7.
//  - Polach's extension for traction (seed section 4, eqs. 6-11; Polach, Wear 258, 2005):
//    friction falling with slip velocity mu(w) = mu0 [(1-A) exp(-B w) + A], w = V s_C, and the
//    two reduction factors k_A (adhesion area) and k_S (slip area), k_S <= k_A <= 1:
//      F = (2 Q mu / pi) (k_A eps / (1 + (k_A eps)^2) + atan(k_S eps)).
//    The 1999 spin term is kept, evaluated with mu(w).
//
// All forces point along the creepage (types.h). Invalid input throws std::invalid_argument
// naming the field and value; no input yields a NaN.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "railtwin/contact/types.h"

namespace railtwin::contact {

/// Rail-condition parameters of Polach's traction model.
struct PolachParameters {
  double mu0 = 0.55;    ///< maximum friction coefficient [-], in (0, 10]
  double A = 0.40;      ///< ratio mu_inf / mu0 [-], in (0, 1]
  double B_spm = 0.60;  ///< exponential friction decrease B [s/m], >= 0
  double kA = 1.00;     ///< reduction factor in the area of adhesion [-], in (0, 1]
  double kS = 0.40;     ///< reduction factor in the area of slip [-], in (0, kA]

  /// Throws std::invalid_argument naming the field and value (e.g. "kS = 0.9 > kA = 0.5").
  void Validate() const;

  /// Constant friction mu, no reduction: Polach 1999.
  static PolachParameters ConstantFriction(double mu);
};

/// Names of the built-in parameter sets (physics.md table): "sbb460-wet-40kmh",
/// "eurosprinter-36kmh", "dry", "wet".
std::span<const std::string_view> NamedParameterSetNames();

/// A built-in set by name; an unknown name throws std::invalid_argument listing the known ones.
PolachParameters NamedParameterSet(std::string_view name);

/// Friction coefficient at slip velocity w [m/s] >= 0 (seed eq. 6).
double FrictionCoefficient(const PolachParameters& params, double slip_velocity_mps);

/// Patch-dependent constants of Polach's method, computed once per patch (Kalker coefficients,
/// G a b, spin factor K_S, ...). Use it when the same patch is evaluated many times.
struct PreparedPatch {
  ContactPatch patch;
  KalkerCoefficients coeff;
  double gab = 0.0;      ///< G a b [N]
  double ks_spin = 0.0;  ///< K_S = 1 + 6.3 (1 - exp(-a/b)) [-]
  // Further constants of the hot path, set by PreparePatch (do not fill in by hand).
  double eps_per_creep = 0.0;       ///< pi G a b / (4 Q): eps = this * C_jj * s_C / mu [-]
  double spin_eps_per_creep = 0.0;  ///< (8/3) G b sqrt(ab) C23 / (Q K_S): eps_S * mu / |s_yC| [-]
  double spin_force_Nm = 0.0;       ///< (9/16) a Q K_S: F_yS = -this * mu * K_M * phi / s_C [N m]
  double two_q_over_pi_N = 0.0;     ///< 2 Q / pi [N]
};

/// Validates the patch and computes the constants; coefficients from KalkerCoefficientsFor.
PreparedPatch PreparePatch(const ContactPatch& patch);
/// Same with given Kalker coefficients (e.g. from elsewhere); they must be finite and > 0.
PreparedPatch PreparePatch(const ContactPatch& patch, const KalkerCoefficients& coeff);

/// Polach 1999 with spin at constant friction mu (in (0, 10]).
CreepForce Polach1999(const PreparedPatch& patch, double mu, const Creepage& creep);

/// Polach's traction model (2005 extension) at vehicle speed V [m/s] (>= 0; the slip velocity
/// is w = V s_C). With ConstantFriction(mu) it equals Polach1999.
CreepForce PolachTraction(const PreparedPatch& patch, const PolachParameters& params,
                          const Creepage& creep, double speed_mps);

/// One contact for the batch API.
struct ContactCase {
  PreparedPatch patch;
  PolachParameters params;
  Creepage creep;
  double speed_mps = 0.0;
};

/// Evaluates many contacts in one call (all wheels of a vehicle, a whole creep curve).
/// out.size() must equal cases.size(). Throws std::invalid_argument naming the case index and
/// field on bad input; `out` is then left untouched for all cases (validated before evaluation).
void EvaluatePolach(std::span<const ContactCase> cases, std::span<CreepForce> out);

/// Adhesion curve mu_x(s_x) = F_x/Q (and mu_y = F_y/Q) of one patch at speed V for the given
/// longitudinal creepages, with constant s_y and spin.
struct CurvePoint {
  double sx = 0.0;    ///< longitudinal creepage [-]
  double mu_x = 0.0;  ///< F_x / Q [-]
  double mu_y = 0.0;  ///< F_y / Q [-]
};
std::vector<CurvePoint> AdhesionCurve(const PreparedPatch& patch, const PolachParameters& params,
                                      double speed_mps, std::span<const double> sx, double sy = 0.0,
                                      double spin_1pm = 0.0);

/// The adhesion optimum of the traction curve mu_x(s_x), s_x in (0, max_creep], at speed V.
struct AdhesionOptimum {
  double mu_max = 0.0;     ///< peak F_x/Q [-]
  double creep_opt = 0.0;  ///< s_x at the peak [-]
  /// false when mu_x still rises at max_creep (no interior optimum, e.g. constant friction):
  /// mu_max and creep_opt are then the values at max_creep.
  bool interior = false;
};
AdhesionOptimum FindAdhesionOptimum(const PreparedPatch& patch, const PolachParameters& params,
                                    double speed_mps, double sy = 0.0, double spin_1pm = 0.0,
                                    double max_creep = 0.5);

}  // namespace railtwin::contact
