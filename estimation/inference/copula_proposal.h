// CopulaProposal: an independence proposal for MH fitted to draws of the
// target (a pilot run): a Gaussian copula with the draws' own marginals.
// Each coordinate gets a monotone piecewise-linear map from a standard
// normal score z to x through the draws' quantiles at evenly spaced z
// knots; beyond the outer knots it approaches the box's bound
// exponentially, starting with the outer segment's slope widened, so the
// proposal never leaves the box and its tails are heavier than the draws'
// (log-normal-like at a bound, where a rate near 0 or a queue that
// cleared put much of the mass). The scores' correlation (inflated)
// carries the dependence.
//
// Why: the lane-cycle posteriors are far from Gaussian in theta (an arrival
// rate near 0 with a log-normal spread, a half-normal residual queue at its
// bound, the two traded against each other), so a Laplace proposal is
// accepted about a third of the time. Skewed, bounded and even bimodal
// marginals are what a quantile map represents exactly.
#ifndef D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_H_
#define D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_H_

#include <Eigen/Core>
#include <array>
#include <optional>
#include <random>
#include <vector>

#include "estimation/inference/copula_proposal_options.h"
#include "estimation/inference/mh_sampler.h"

namespace d2tsc {

class CopulaProposal {
 public:
  static constexpr int kMaxKnots = 41;

  // Fits the proposal to `draws` (at least 20, any order; repeats allowed).
  // Returns nothing when the draws have no spread in some coordinate that
  // the box allows (a stuck pilot), or the scores' covariance is singular.
  static std::optional<CopulaProposal> Fit(const std::vector<Point3>& draws,
                                           const Box& box,
                                           const CopulaProposalOptions& o);

  // A draw, inside the box.
  Point3 Draw(std::mt19937_64& rng) const;
  // The same draw (the same random numbers) and its log q, computed from
  // its normal scores rather than by inverting the maps (LogDensity).
  Point3 Draw(std::mt19937_64& rng, double* log_density) const;
  // The draw Draw makes from its random numbers: the component uniform
  // `pick` and three standard normals.
  Point3 DrawFrom(double pick, const Eigen::Vector3d& normals,
                  double* log_density) const;
  // `count` draws at once, in SIMD lanes (copula_proposal_batch.h): the
  // i-th from its component uniform pick[i] and standard normals
  // n0..n2[i], into x0..x2[i] with its log q, as Draw gives them to
  // rounding.
  void DrawBatch(const double* pick, const double* n0, const double* n1,
                 const double* n2, int count, double* x0, double* x1,
                 double* x2, double* log_q) const;
  // log q(x), normalised over the box (-infinity on or outside it).
  double LogDensity(const Point3& x) const;
  // Normal score of x_d, and the log of dz/dx there.
  double Score(int d, double x, double* log_slope) const;
  double Value(int d, double z) const;
  // Value and the log of dz/dx there.
  double Value(int d, double z, double* log_slope) const;
  // x_d moved just inside the box's open interval.
  double Inside(int d, double x) const;

 private:
  struct Marginal {
    std::array<double, kMaxKnots> x{};
    std::array<double, kMaxKnots> log_slope{};  // log dz/dx per segment
    // dx/dz at the outer knots, beyond which the map approaches the box's
    // bounds exponentially (log-normal-like tails at a bound).
    double slope_low = 1.0, slope_high = 1.0;
    double lower = 0.0, upper = 1.0;
    // Of the tails, precomputed: log of the gap between the outer knot and
    // the bound, the tail's rate gap / slope (dz per unit log gap), its log.
    double log_gap_low = 0.0, log_gap_high = 0.0;
    double rate_low = 1.0, rate_high = 1.0;
    double log_rate_low = 0.0, log_rate_high = 0.0;
  };
  std::array<Marginal, 3> marginals_;
  double z0_ = -2.5, dz_ = 0.25;
  int knots_ = 21;
  struct Component {
    Eigen::Matrix3d chol = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d chol_inv = Eigen::Matrix3d::Identity();
    double log_norm = 0.0;  // with the log of the component's share
  };
  std::array<Component, 2> components_;  // the main and the wide one
  double wide_share_ = 0.0;
  // log of the mixture's normal density at scores z.
  double LogScoreDensity(const Eigen::Vector3d& z) const;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_H_
