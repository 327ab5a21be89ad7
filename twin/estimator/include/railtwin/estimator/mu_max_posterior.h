// The published μ_max as a posterior (docs/estimator.md, "Published μ_max"): the estimator's
// health and classification part. Pure: values in, values out.
#pragma once

#include <array>
#include <cstddef>

namespace railtwin::estimator {

/// Standard normal distribution function Φ(x).
double NormalCdf(double x);

/// The posterior of μ_max that the estimator publishes (docs/estimator.md, "Published μ_max"):
/// a uniform prior on [lower, upper], the fit's μ_max as a Gaussian measurement
/// N(fit_mu, fit_std²) (fit_std = inf: no fit), and the data's lower bound
/// μ_max >= bound measured with std bound_std > 0 (likelihood Φ((μ − bound)/bound_std)).
/// Evaluated on a grid of 121 points over the support; mean and std are its moments, and
/// Mass(lo, hi) the posterior probability of [lo, hi).
class MuMaxPosterior {
 public:
  MuMaxPosterior(double fit_mu, double fit_std, double bound, double bound_std, double lower,
                 double upper);
  double mean() const { return mean_; }
  double std() const { return std_; }
  double Mass(double lo, double hi) const;

 private:
  static constexpr std::size_t kGrid = 121;
  std::array<double, kGrid> x_{}, w_{};
  double mean_ = 0.0, std_ = 0.0;
};

}  // namespace railtwin::estimator
