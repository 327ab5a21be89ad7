#include "railtwin/estimator/mu_max_posterior.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace railtwin::estimator {

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

MuMaxPosterior::MuMaxPosterior(double fit_mu, double fit_std, double bound, double bound_std,
                               double lower, double upper) {
  // Support: the prior's interval, narrowed to where the likelihoods are not negligible (12σ
  // of either), so that a narrow posterior is resolved by the grid as well as a wide one.
  const bool fit = std::isfinite(fit_mu) && std::isfinite(fit_std) && fit_std > 0.0;
  double a = lower, b = upper;
  if (fit) {
    a = std::max(a, std::min(fit_mu - 12.0 * fit_std, bound - 12.0 * bound_std));
    b = std::min(b, std::max(fit_mu + 12.0 * fit_std, bound + 12.0 * bound_std));
  } else {
    a = std::max(a, bound - 12.0 * bound_std);
  }
  if (!(b > a)) {
    // Every likelihood lies outside the prior: the posterior sits at the prior's nearest edge.
    a = b = std::clamp(fit ? fit_mu : bound, lower, upper);
  }
  double lmax = -HUGE_VAL;
  for (std::size_t j = 0; j < kGrid; ++j) {
    const double x = a + (b - a) * static_cast<double>(j) / (kGrid - 1);
    x_[j] = x;
    double l = std::log(std::max(NormalCdf((x - bound) / bound_std), 1e-300));
    if (fit) l -= 0.5 * std::pow((x - fit_mu) / fit_std, 2);
    w_[j] = l;
    lmax = std::max(lmax, l);
  }
  double sw = 0.0, sx = 0.0;
  for (std::size_t j = 0; j < kGrid; ++j) {
    const double trap = (j == 0 || j + 1 == kGrid) ? 0.5 : 1.0;
    w_[j] = trap * std::exp(w_[j] - lmax);
    sw += w_[j];
    sx += w_[j] * x_[j];
  }
  mean_ = sx / sw;
  double sv = 0.0;
  for (std::size_t j = 0; j < kGrid; ++j) {
    w_[j] /= sw;
    sv += w_[j] * (x_[j] - mean_) * (x_[j] - mean_);
  }
  // The grid's own resolution as a floor (h²/12 of a cell).
  const double h = (b - a) / (kGrid - 1);
  std_ = std::sqrt(sv + h * h / 12.0);
}

double MuMaxPosterior::Mass(double lo, double hi) const {
  double m = 0.0;
  for (std::size_t j = 0; j < kGrid; ++j) {
    if (x_[j] >= lo && x_[j] < hi) m += w_[j];
  }
  return m;
}

}  // namespace railtwin::estimator
