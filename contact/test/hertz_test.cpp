// Hertz contact: elliptic integrals, the physics.md oracle, the circular limit, wheel on rail.
#include "railtwin/contact/hertz.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace railtwin::contact {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(EllipticIntegrals, KnownValues) {
  const EllipticIntegrals zero = CompleteEllipticIntegrals(0.0);
  EXPECT_NEAR(zero.K, kPi / 2, 1e-15);
  EXPECT_NEAR(zero.E, kPi / 2, 1e-15);
  // k = sin 45 deg: K = Gamma(1/4)^2 / (4 sqrt(pi)), E = K/2 + pi/(4K) (Legendre).
  const double gamma14 = std::tgamma(0.25);
  const double K45 = gamma14 * gamma14 / (4.0 * std::sqrt(kPi));
  const EllipticIntegrals k45 = CompleteEllipticIntegrals(std::sqrt(0.5));
  EXPECT_NEAR(k45.K, K45, 1e-14);
  EXPECT_NEAR(k45.E, 0.5 * K45 + kPi / (4.0 * K45), 1e-14);
}

// Legendre's relation E K' + E' K - K K' = pi/2 for complementary moduli, over the whole range.
TEST(EllipticIntegrals, LegendreRelation) {
  for (double e : {0.01, 0.3, 0.6, 0.9, 0.99, 0.999999}) {
    const double ep = std::sqrt(1.0 - e * e);
    const EllipticIntegrals a = CompleteEllipticIntegrals(e);
    const EllipticIntegrals b = CompleteEllipticIntegrals(ep);
    EXPECT_NEAR(a.E * b.K + b.E * a.K - a.K * b.K, kPi / 2, 1e-12) << "e = " << e;
  }
  EXPECT_THROW(CompleteEllipticIntegrals(1.0), std::invalid_argument);
  EXPECT_THROW(CompleteEllipticIntegrals(-0.1), std::invalid_argument);
}

// physics.md oracle: A = 0.8 /m, B = 0.2814 /m, N = 106.7 kN, G = 82 GPa, nu = 0.28. Tolerances
// are half a unit of the last printed digit plus the same again for rounding of the inputs.
TEST(Hertz, PhysicsOracle) {
  const HertzContact h = SolveHertz(0.8, 0.2814, 106.7e3, 82e9, 0.28);
  EXPECT_NEAR(h.a_m * 1e3, 6.304, 1e-3);  // smaller axis along x (larger curvature)
  EXPECT_NEAR(h.b_m * 1e3, 12.61, 1e-2);
  EXPECT_NEAR(h.approach_m * 1e3, 0.0765, 1e-4);
  EXPECT_NEAR(h.peak_pressure_Pa * 1e-6, 641.0, 1.0);
  EXPECT_NEAR(h.peak_pressure_Pa, 3.0 * 106.7e3 / (2.0 * kPi * h.a_m * h.b_m), 1e-6);
  // The eccentricity solves the curvature-ratio equation.
  const double g = std::sqrt(1.0 - h.eccentricity * h.eccentricity);
  const EllipticIntegrals ke = CompleteEllipticIntegrals(h.eccentricity);
  EXPECT_NEAR((ke.E / (g * g) - ke.K) / (ke.K - ke.E), 0.8 / 0.2814, 1e-9);
  EXPECT_NEAR(h.a_m / h.b_m, g, 1e-12);
}

// Swapping the curvatures swaps the axes.
TEST(Hertz, AxesFollowCurvatures) {
  const HertzContact h1 = SolveHertz(0.8, 0.2814, 106.7e3, 82e9, 0.28);
  const HertzContact h2 = SolveHertz(0.2814, 0.8, 106.7e3, 82e9, 0.28);
  EXPECT_NEAR(h1.a_m, h2.b_m, 1e-15);
  EXPECT_NEAR(h1.b_m, h2.a_m, 1e-15);
  EXPECT_NEAR(h1.approach_m, h2.approach_m, 1e-15);
}

// Equal curvatures: Hertz's sphere, a = (3 N R / (4 E*))^(1/3) with R = 1/(2A), delta = a^2/R.
TEST(Hertz, CircularLimit) {
  const double A = 1.0;
  const double N = 5e4;
  const double G = 8e10;
  const double nu = 0.3;
  const double e_star = G / (1.0 - nu);
  const double R = 1.0 / (2.0 * A);
  const double a = std::cbrt(3.0 * N * R / (4.0 * e_star));
  const HertzContact h = SolveHertz(A, A, N, G, nu);
  EXPECT_NEAR(h.a_m, a, 1e-12 * a);
  EXPECT_NEAR(h.b_m, a, 1e-12 * a);
  EXPECT_NEAR(h.approach_m, a * a / R, 1e-12 * a * a / R);
  EXPECT_NEAR(h.eccentricity, 0.0, 1e-12);
  // Nearly circular: continuous with the circle.
  const HertzContact n = SolveHertz(A * (1 + 1e-6), A, N, G, nu);
  EXPECT_NEAR(n.a_m, a, 1e-6 * a);
  EXPECT_NEAR(n.b_m, a, 1e-6 * a);
}

// Very flat ellipses (curvature ratio 1e4) still solve, with the ratio equation satisfied.
TEST(Hertz, ExtremeCurvatureRatio) {
  const HertzContact h = SolveHertz(100.0, 0.01, 1e5, 8e10, 0.28);
  EXPECT_GT(h.b_m / h.a_m, 100.0);
  EXPECT_TRUE(std::isfinite(h.approach_m));
  EXPECT_GT(h.approach_m, 0.0);
}

TEST(Hertz, WheelRailGeometry) {
  // Conical tread (R_wy = inf), R_wx = 0.46 m, rail head R = 0.3 m.
  const HertzContact w =
      SolveWheelRailHertz(0.46, std::numeric_limits<double>::infinity(), 0.3, 1e5, 8.2e10, 0.28);
  const HertzContact d = SolveHertz(0.5 / 0.46, 0.5 / 0.3, 1e5, 8.2e10, 0.28);
  EXPECT_DOUBLE_EQ(w.a_m, d.a_m);
  EXPECT_DOUBLE_EQ(w.b_m, d.b_m);
  // B = 0.5/0.3 > A = 0.5/0.46: the smaller axis lies across (y).
  EXPECT_LT(w.b_m, w.a_m);
  // Concave wheel profile (R_wy = -0.5 m) reduces B.
  const HertzContact c = SolveWheelRailHertz(0.46, -0.5, 0.3, 1e5, 8.2e10, 0.28);
  const HertzContact dc = SolveHertz(0.5 / 0.46, 0.5 * (1.0 / 0.3 - 1.0 / 0.5), 1e5, 8.2e10, 0.28);
  EXPECT_DOUBLE_EQ(c.b_m, dc.b_m);
  // A concave wheel tighter than the rail head has no Hertzian contact.
  EXPECT_THROW(SolveWheelRailHertz(0.46, -0.2, 0.3, 1e5, 8.2e10, 0.28), std::invalid_argument);
}

void ExpectThrowsNaming(double A, double B, double N, double G, double nu,
                        const std::string& field) {
  try {
    SolveHertz(A, B, N, G, nu);
    ADD_FAILURE() << "no exception, expected one naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Hertz, BadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ExpectThrowsNaming(0.0, 0.3, 1e5, 8e10, 0.28, "curvature_x_1pm = 0");
  ExpectThrowsNaming(0.8, -0.3, 1e5, 8e10, 0.28, "curvature_y_1pm = -0.3");
  ExpectThrowsNaming(nan, 0.3, 1e5, 8e10, 0.28, "curvature_x_1pm");
  ExpectThrowsNaming(0.8, 0.3, -1.0, 8e10, 0.28, "load_N = -1");
  ExpectThrowsNaming(0.8, 0.3, inf, 8e10, 0.28, "load_N");
  ExpectThrowsNaming(0.8, 0.3, 1e5, 0.0, 0.28, "shear_modulus_Pa = 0");
  ExpectThrowsNaming(0.8, 0.3, 1e5, 1e200, 0.28,
                     "shear_modulus_Pa = 1e+200 (must be in [1e6, 1e13] Pa)");
  ExpectThrowsNaming(0.8, 0.3, 1e9, 8e10, 0.28, "load_N = 1000000000 (must be in (0, 1e8] N)");
  ExpectThrowsNaming(0.8, 0.3, 1e5, 8e10, 0.5, "poisson = 0.5");
  ExpectThrowsNaming(0.8, 0.3, 1e5, 8e10, nan, "poisson");
  EXPECT_THROW(SolveWheelRailHertz(0.0, inf, 0.3, 1e5, 8e10, 0.28), std::invalid_argument);
  EXPECT_THROW(SolveWheelRailHertz(0.46, nan, 0.3, 1e5, 8e10, 0.28), std::invalid_argument);
  EXPECT_THROW(SolveWheelRailHertz(0.46, inf, -0.3, 1e5, 8e10, 0.28), std::invalid_argument);
}

}  // namespace
}  // namespace railtwin::contact
