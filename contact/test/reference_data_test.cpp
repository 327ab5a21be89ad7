// Agreement with CONTACT (Vollebregt's implementation of Kalker's theories), tests/data/contact.
// CONTACT reports the force opposing the creepage: its forces are negated here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "railtwin/contact/fastsim.h"
#include "railtwin/contact/polach.h"

namespace railtwin::contact {
namespace {

using Row = std::vector<double>;

// Plain CSV of numbers with one header line.
std::vector<Row> ReadCsv(const std::string& name) {
  const std::string path = std::string(RAILTWIN_REFERENCE_DATA_DIR) + "/contact/" + name;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    Row row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Columns of exact-ab1.csv and fastsim-ab1.csv.
enum Col { kAoverB = 1, kA, kB, kN, kG, kNu, kMu, kXi, kEta, kPhi, kFx, kFy };

struct AbCase {
  ContactPatch patch;
  double mu;
  Creepage creep;
  double fx_N, fy_N;  // railtwin sign
};

std::vector<AbCase> ReadAbCases(const std::string& name) {
  std::vector<AbCase> out;
  for (const Row& r : ReadCsv(name)) {
    EXPECT_EQ(r.size(), 14u);
    if (r.size() != 14u) continue;
    AbCase c;
    c.patch.load_N = r[kN];
    c.patch.a_m = r[kA] * 1e-3;
    c.patch.b_m = r[kB] * 1e-3;
    c.patch.shear_modulus_Pa = r[kG] * 1e6;  // N/mm^2
    c.patch.poisson = r[kNu];
    c.mu = r[kMu];
    c.creep = {r[kXi], r[kEta], r[kPhi] * 1e3};  // rad/mm -> 1/m
    c.fx_N = -r[kFx];
    c.fy_N = -r[kFy];
    out.push_back(c);
  }
  return out;
}

// Polach vs the exact theory, a = b, 54 cases. Polach's method replaces the exact traction
// distribution by a linearly growing one (seed eq. 2) and approaches saturation more gradually;
// without spin it stays within a few % of mu N (worst here: 5.7 % at combined creepage in the
// transition to full slip), so the bound is 7 %. With spin the method lets spin enter only via
// s_yC and a separate lateral term F_yS, which at phi a comparable to the creepages
// (phi = 0.5 /m: phi a = 3.4e-3) misses by up to 15-17 % of mu N: bound 20 %.
TEST(ReferenceData, PolachVsExactTheory) {
  const std::vector<AbCase> cases = ReadAbCases("exact-ab1.csv");
  ASSERT_EQ(cases.size(), 54u);
  double worst_no_spin = 0.0;
  double worst_spin = 0.0;
  for (const AbCase& c : cases) {
    const CreepForce f = Polach1999(PreparePatch(c.patch), c.mu, c.creep);
    const double mun = c.mu * c.patch.load_N;
    const double err = std::max(std::fabs(f.fx_N - c.fx_N), std::fabs(f.fy_N - c.fy_N)) / mun;
    const double tol = c.creep.spin_1pm == 0.0 ? 0.07 : 0.20;
    EXPECT_LT(err, tol) << "xi = " << c.creep.sx << " eta = " << c.creep.sy
                        << " phi = " << c.creep.spin_1pm;
    double& worst = c.creep.spin_1pm == 0.0 ? worst_no_spin : worst_spin;
    worst = std::max(worst, err);
    // Signs: along the creepage, like CONTACT's negated forces.
    if (std::fabs(c.fx_N) > 0.01 * mun) {
      EXPECT_GT(f.fx_N * c.fx_N, 0.0);
    }
    if (std::fabs(c.fy_N) > 0.01 * mun) {
      EXPECT_GT(f.fy_N * c.fy_N, 0.0);
    }
  }
  RecordProperty("worst_no_spin_of_muN", std::to_string(worst_no_spin));
  RecordProperty("worst_spin_of_muN", std::to_string(worst_spin));
}

// FASTSIM at 200 x 200 (the resolution CONTACT used) vs CONTACT's FASTSIM: both discretise the
// same continuous algorithm (different grids: strips here, a rectangular grid there), so they
// agree to discretisation error, 1 % of mu N (observed 0.25 %).
TEST(ReferenceData, FastsimVsContactFastsim) {
  const std::vector<AbCase> cases = ReadAbCases("fastsim-ab1.csv");
  ASSERT_EQ(cases.size(), 54u);
  for (const AbCase& c : cases) {
    const CreepForce f = Fastsim(PreparePatch(c.patch), c.mu, c.creep, {200, 200});
    const double mun = c.mu * c.patch.load_N;
    EXPECT_NEAR(f.fx_N, c.fx_N, 0.01 * mun)
        << "xi = " << c.creep.sx << " eta = " << c.creep.sy << " phi = " << c.creep.spin_1pm;
    EXPECT_NEAR(f.fy_N, c.fy_N, 0.01 * mun)
        << "xi = " << c.creep.sx << " eta = " << c.creep.sy << " phi = " << c.creep.spin_1pm;
  }
}

// tractcurv example: Eurosprinter contact, V = 10 m/s, longitudinal creepage only.
ContactPatch TractcurvPatch() {
  ContactPatch p;
  p.load_N = 106.7e3;
  p.a_m = 6.304e-3;
  p.b_m = 12.61e-3;
  p.shear_modulus_Pa = 82e9;
  p.poisson = 0.28;
  return p;
}

std::map<int, std::vector<std::pair<double, double>>> ReadSeries() {
  std::map<int, std::vector<std::pair<double, double>>> series;
  for (const Row& r : ReadCsv("tractcurv-series.csv")) {
    EXPECT_EQ(r.size(), 3u);
    if (r.size() == 3u) series[static_cast<int>(r[0])].push_back({r[1], -r[2]});
  }
  return series;
}

// Series 1 (exact theory, mu = 0.33) vs Polach 1999: same 7 % of mu N bound as above (worst here
// 6.1 % at s_x = 2.8e-3, where the exact curve has already saturated).
TEST(ReferenceData, TractcurvExactVsPolach) {
  const auto series = ReadSeries();
  ASSERT_EQ(series.at(1).size(), 30u);
  const PreparedPatch pp = PreparePatch(TractcurvPatch());
  const double mun = 0.33 * 106.7e3;
  for (const auto& [sx, fx] : series.at(1)) {
    EXPECT_NEAR(Polach1999(pp, 0.33, {sx, 0.0, 0.0}).fx_N, fx, 0.07 * mun) << "s_x = " << sx;
  }
}

// Series 3 (CONTACT's FASTSIM, parabolic bound, mu = 0.33) vs FASTSIM 200 x 200: 2 % of mu N.
// CONTACT's initial slope here is 3 % above Kalker's linear theory with table E.3 (its own
// coefficients), which shows as up to 1.3 % of mu N in the transition region.
TEST(ReferenceData, TractcurvFastsimVsFastsim) {
  const auto series = ReadSeries();
  ASSERT_EQ(series.at(3).size(), 30u);
  const PreparedPatch pp = PreparePatch(TractcurvPatch());
  const double mun = 0.33 * 106.7e3;
  for (const auto& [sx, fx] : series.at(3)) {
    EXPECT_NEAR(Fastsim(pp, 0.33, {sx, 0.0, 0.0}, {200, 200}).fx_N, fx, 0.02 * mun)
        << "s_x = " << sx;
  }
}

// Series 4: CONTACT's modified FASTSIM fitted to the same measurements as eurosprinter-36kmh.
// The two models differ by construction at small creepage (k0, alpha_inf vs kA, kS), so the
// comparison is qualitative: the peak value within 0.003 (1 % of mu0), the peak creepage between
// the series' samples that lie within 0.3 % of its maximum (0.018 to 0.025), and beyond
// s_x = 0.01 the curves within 2 % of mu0 Q.
TEST(ReferenceData, TractcurvModifiedFastsimVsPolachTraction) {
  const auto series = ReadSeries();
  const auto& s4 = series.at(4);
  ASSERT_EQ(s4.size(), 30u);
  const PreparedPatch pp = PreparePatch(TractcurvPatch());
  const PolachParameters es = NamedParameterSet("eurosprinter-36kmh");
  const double q = 106.7e3;
  const auto peak = std::max_element(
      s4.begin(), s4.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const AdhesionOptimum o = FindAdhesionOptimum(pp, es, 10.0);
  ASSERT_TRUE(o.interior);
  EXPECT_NEAR(o.mu_max, peak->second / q, 0.003);
  EXPECT_GE(o.creep_opt, 0.018);
  EXPECT_LE(o.creep_opt, 0.025);
  for (const auto& [sx, fx] : s4) {
    if (sx < 0.01) continue;
    EXPECT_NEAR(PolachTraction(pp, es, {sx, 0.0, 0.0}, 10.0).fx_N, fx, 0.02 * es.mu0 * q)
        << "s_x = " << sx;
  }
}

}  // namespace
}  // namespace railtwin::contact
