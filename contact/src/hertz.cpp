// Hertz's elliptic contact (see hertz.h for the equations).
#include "railtwin/contact/hertz.h"

#include <cmath>
#include <numbers>

#include "detail.h"

namespace railtwin::contact {

namespace {

// K and E from the modulus e and the complementary modulus k' = sqrt(1 - e^2), passed separately
// so that very flat ellipses (k' -> 0, e rounds to 1) keep full precision.
EllipticIntegrals EllipticFromModuli(double e, double k_prime) {
  // Arithmetic-geometric mean: K = pi / (2 M(1, k')), E = K (1 - sum_n 2^(n-1) c_n^2), c_0 = e,
  // c_{n+1} = (a_n - b_n)/2.
  double a = 1.0;
  double b = k_prime;
  double c = e;
  double sum = 0.5 * c * c;
  double pow2 = 0.5;
  // Convergence is quadratic; stop once c is at rounding level (it then stalls at ~1 ulp, and
  // further terms, weighted by 2^n, would only add rounding noise).
  for (int n = 0; n < 64 && std::fabs(c) > 1e-15 * a; ++n) {
    const double an = 0.5 * (a + b);
    c = 0.5 * (a - b);
    b = std::sqrt(a * b);
    a = an;
    pow2 *= 2.0;
    sum += pow2 * c * c;
  }
  const double K = std::numbers::pi / (2.0 * a);
  return {K, K * (1.0 - sum)};
}

}  // namespace

EllipticIntegrals CompleteEllipticIntegrals(double e) {
  if (!(e >= 0.0 && e < 1.0)) detail::ThrowField("", "e", e, "(modulus must be in [0, 1))");
  return EllipticFromModuli(e, std::sqrt((1.0 - e) * (1.0 + e)));
}

namespace {

// (E/g^2 - K) / (K - E) as a function of the axis ratio g in (0, 1); tends to 1 as g -> 1 and
// grows without bound as g -> 0, monotonically.
double CurvatureRatioOf(double g) {
  const double e = std::sqrt((1.0 - g) * (1.0 + g));
  const EllipticIntegrals ke = EllipticFromModuli(e, g);
  return (ke.E / (g * g) - ke.K) / (ke.K - ke.E);
}

// Axis ratio g (minor/major) for the curvature ratio r = max(A,B)/min(A,B) >= 1.
double SolveAxisRatio(double r) {
  if (r <= 1.0 + 1e-12) return 1.0;
  // Bisection on log g: robust for any ratio; 200 halvings of [1e-12, 1) reach full precision.
  double lo = std::log(1e-12);  // ratio at lo is ~1e23, beyond any physical curvature ratio
  double hi = std::log(1.0 - 1e-9);
  if (CurvatureRatioOf(std::exp(hi)) >= r) return std::exp(hi);
  if (CurvatureRatioOf(std::exp(lo)) <= r) return std::exp(lo);
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (CurvatureRatioOf(std::exp(mid)) > r) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace

HertzContact SolveHertz(double curvature_x_1pm, double curvature_y_1pm, double load_N,
                        double shear_modulus_Pa, double poisson) {
  if (!detail::PositiveFinite(curvature_x_1pm)) {
    detail::ThrowField("", "curvature_x_1pm", curvature_x_1pm, "(must be finite and > 0)");
  }
  if (!detail::PositiveFinite(curvature_y_1pm)) {
    detail::ThrowField("", "curvature_y_1pm", curvature_y_1pm, "(must be finite and > 0)");
  }
  if (!detail::PositiveFinite(load_N)) {
    detail::ThrowField("", "load_N", load_N, "(must be finite and > 0)");
  }
  if (!(shear_modulus_Pa >= kMinShearModulus_Pa && shear_modulus_Pa <= kMaxShearModulus_Pa)) {
    detail::ThrowField("", "shear_modulus_Pa", shear_modulus_Pa, "(must be in [1e6, 1e13] Pa)");
  }
  if (load_N > kMaxLoad_N) detail::ThrowField("", "load_N", load_N, "(must be in (0, 1e8] N)");
  if (!(poisson >= 0.0 && poisson < 0.5)) {
    detail::ThrowField("", "poisson", poisson, "(must be in [0, 0.5))");
  }
  const double A = curvature_x_1pm;
  const double B = curvature_y_1pm;
  const double r = std::fmax(A, B) / std::fmin(A, B);
  const double g = SolveAxisRatio(r);
  const double e = std::sqrt((1.0 - g) * (1.0 + g));
  const EllipticIntegrals ke = EllipticFromModuli(e, g);
  const double e_star = shear_modulus_Pa / (1.0 - poisson);
  const double rho = 2.0 / (A + B);
  const double sg = std::sqrt(g);
  const double c = std::cbrt(3.0 * load_N * rho * ke.E / (4.0 * std::numbers::pi * e_star * sg));
  const double minor = c * sg;
  const double major = c / sg;
  HertzContact out;
  // The smaller semi-axis lies along the direction of larger curvature.
  out.a_m = A >= B ? minor : major;
  out.b_m = A >= B ? major : minor;
  out.approach_m = 2.0 * minor * minor * ke.K / (rho * ke.E);
  out.peak_pressure_Pa = 3.0 * load_N / (2.0 * std::numbers::pi * out.a_m * out.b_m);
  out.eccentricity = e;
  return out;
}

HertzContact SolveWheelRailHertz(double wheel_rolling_radius_m, double wheel_transverse_radius_m,
                                 double rail_head_radius_m, double load_N, double shear_modulus_Pa,
                                 double poisson) {
  if (!detail::PositiveFinite(wheel_rolling_radius_m)) {
    detail::ThrowField("", "wheel_rolling_radius_m", wheel_rolling_radius_m,
                       "(must be finite and > 0)");
  }
  if (std::isnan(wheel_transverse_radius_m) || wheel_transverse_radius_m == 0.0 ||
      wheel_transverse_radius_m == -HUGE_VAL) {
    detail::ThrowField("", "wheel_transverse_radius_m", wheel_transverse_radius_m,
                       "(must be non-zero; +inf for a conical tread, negative if concave)");
  }
  if (!detail::PositiveFinite(rail_head_radius_m)) {
    detail::ThrowField("", "rail_head_radius_m", rail_head_radius_m, "(must be finite and > 0)");
  }
  const double A = 0.5 / wheel_rolling_radius_m;  // straight rail: 1/R_rx = 0
  const double B = 0.5 * (1.0 / wheel_transverse_radius_m + 1.0 / rail_head_radius_m);
  if (!(B > 0.0)) {
    detail::ThrowField("", "wheel_transverse_radius_m", wheel_transverse_radius_m,
                       "(concave wheel profile conforms to or encloses the rail head: no "
                       "Hertzian contact)");
  }
  return SolveHertz(A, B, load_N, shear_modulus_Pa, poisson);
}

}  // namespace railtwin::contact
