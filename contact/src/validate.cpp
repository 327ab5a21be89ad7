// Input validation: every check names the field and the offending value.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "detail.h"
#include "railtwin/contact/fastsim.h"
#include "railtwin/contact/polach.h"
#include "railtwin/contact/types.h"

namespace railtwin::contact {
namespace detail {

std::string FieldValue(std::string_view field, double value) {
  // Shortest of %.15g / %.17g that reads back as the same double ("0.3", not
  // "0.29999999999999999").
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.15g", value);
  if (std::isfinite(value) && std::strtod(buf, nullptr) != value) {
    std::snprintf(buf, sizeof(buf), "%.17g", value);
  }
  std::string out(field);
  out += " = ";
  out += buf;
  return out;
}

void ThrowField(std::string_view prefix, std::string_view field, double value,
                std::string_view requirement) {
  std::string msg(prefix);
  msg += FieldValue(field, value);
  msg += ' ';
  msg += requirement;
  throw std::invalid_argument(msg);
}

namespace {
void RequirePositive(std::string_view prefix, std::string_view field, double v) {
  if (!PositiveFinite(v)) ThrowField(prefix, field, v, "(must be finite and > 0)");
}
void RequireFinite(std::string_view prefix, std::string_view field, double v) {
  if (!std::isfinite(v)) ThrowField(prefix, field, v, "(must be finite)");
}
}  // namespace

void ValidatePatch(const ContactPatch& p, std::string_view prefix) {
  RequirePositive(prefix, "load_N", p.load_N);
  RequirePositive(prefix, "a_m", p.a_m);
  RequirePositive(prefix, "b_m", p.b_m);
  RequirePositive(prefix, "shear_modulus_Pa", p.shear_modulus_Pa);
  // Magnitude limits: far outside them the products overflow or underflow (FASTSIM returned
  // -0 N for G = 1e200) and the number is a typing error, not a material.
  if (p.load_N > kMaxLoad_N) ThrowField(prefix, "load_N", p.load_N, "(must be in (0, 1e8] N)");
  if (p.a_m > kMaxSemiAxis_m) ThrowField(prefix, "a_m", p.a_m, "(must be in (0, 1] m)");
  if (p.b_m > kMaxSemiAxis_m) ThrowField(prefix, "b_m", p.b_m, "(must be in (0, 1] m)");
  if (p.shear_modulus_Pa < kMinShearModulus_Pa || p.shear_modulus_Pa > kMaxShearModulus_Pa) {
    ThrowField(prefix, "shear_modulus_Pa", p.shear_modulus_Pa, "(must be in [1e6, 1e13] Pa)");
  }
  if (!(p.poisson >= 0.0 && p.poisson <= 0.5)) {
    ThrowField(prefix, "poisson", p.poisson, "(must be in [0, 0.5])");
  }
}

void ValidateCreep(const Creepage& c, std::string_view prefix) {
  RequireFinite(prefix, "sx", c.sx);
  RequireFinite(prefix, "sy", c.sy);
  RequireFinite(prefix, "spin_1pm", c.spin_1pm);
}

void ValidateParams(const PolachParameters& q, std::string_view prefix) {
  // Friction coefficients above 10 are not physical; the bound keeps every product finite.
  if (!(q.mu0 > 0.0 && q.mu0 <= 10.0)) ThrowField(prefix, "mu0", q.mu0, "(must be in (0, 10])");
  if (!(q.A > 0.0 && q.A <= 1.0)) ThrowField(prefix, "A", q.A, "(must be in (0, 1])");
  if (!(q.B_spm >= 0.0 && q.B_spm < HUGE_VAL)) {
    ThrowField(prefix, "B_spm", q.B_spm, "(must be finite and >= 0)");
  }
  if (!(q.kA > 0.0 && q.kA <= 1.0)) ThrowField(prefix, "kA", q.kA, "(must be in (0, 1])");
  RequirePositive(prefix, "kS", q.kS);
  if (q.kS > q.kA) {
    std::string msg(prefix);
    msg += FieldValue("kS", q.kS) + " > " + FieldValue("kA", q.kA) + " (need kS <= kA)";
    throw std::invalid_argument(msg);
  }
}

void ValidateSpeed(double v, std::string_view prefix) {
  if (!(v >= 0.0 && v < HUGE_VAL)) ThrowField(prefix, "speed_mps", v, "(must be finite and >= 0)");
}

void ValidateMu(double mu, std::string_view prefix) {
  if (!(mu > 0.0 && mu <= 10.0)) ThrowField(prefix, "mu", mu, "(must be in (0, 10])");
}

void ValidatePrepared(const PreparedPatch& p, std::string_view prefix) {
  ValidatePatch(p.patch, prefix);
  RequirePositive(prefix, "coeff.c11", p.coeff.c11);
  RequirePositive(prefix, "coeff.c22", p.coeff.c22);
  RequirePositive(prefix, "coeff.c23", p.coeff.c23);
  RequirePositive(prefix, "gab (use PreparePatch)", p.gab);
  RequirePositive(prefix, "ks_spin (use PreparePatch)", p.ks_spin);
  RequirePositive(prefix, "eps_per_creep (use PreparePatch)", p.eps_per_creep);
  RequirePositive(prefix, "spin_eps_per_creep (use PreparePatch)", p.spin_eps_per_creep);
  RequirePositive(prefix, "spin_force_Nm (use PreparePatch)", p.spin_force_Nm);
  RequirePositive(prefix, "two_q_over_pi_N (use PreparePatch)", p.two_q_over_pi_N);
}

}  // namespace detail

void ContactPatch::Validate() const { detail::ValidatePatch(*this, ""); }
void Creepage::Validate() const { detail::ValidateCreep(*this, ""); }
void PolachParameters::Validate() const { detail::ValidateParams(*this, ""); }

void FastsimOptions::Validate() const {
  if (nx < 1 || nx > 2000) {
    detail::ThrowField("", "nx", static_cast<double>(nx), "(must be in [1, 2000])");
  }
  if (ny < 1 || ny > 2000) {
    detail::ThrowField("", "ny", static_cast<double>(ny), "(must be in [1, 2000])");
  }
}

}  // namespace railtwin::contact
