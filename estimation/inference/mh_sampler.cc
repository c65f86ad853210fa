#include "estimation/inference/mh_sampler.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <boost/random/exponential_distribution.hpp>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <random>

#include "estimation/inference/normal_block.h"
#include "estimation/inference/unit_uniform.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

void LogDensity::EvaluateBatch(const double* x0, const double* x1,
                               const double* x2, int count, double* out) const {
  for (int i = 0; i < count; ++i) out[i] = (*this)(Point3(x0[i], x1[i], x2[i]));
}

double CountedLogDensity(const LogDensity& target, const Point3& x,
                         int* nonfinite) {
  return CountedValue(target(x), nonfinite);
}

double CountedBatchDensity(const LogDensity& target, const Point3& x,
                           int* nonfinite) {
  double out;
  target.EvaluateBatch(&x[0], &x[1], &x[2], 1, &out);
  return CountedValue(out, nonfinite);
}

double Reflect(double y, double lo, double hi) {
  if (y >= lo && y <= hi) return y;
  const double w = hi - lo;
  if (w <= 0) return lo;
  // Fold y into [lo, hi] by repeated reflection, in closed form.
  double z = std::fmod(y - lo, 2.0 * w);
  if (z < 0) z += 2.0 * w;
  return lo + (z <= w ? z : 2.0 * w - z);
}

void SamplerOptions::Validate() const {
  if (chains < 1) throw OptionError("chains", "must be at least 1");
  if (iterations < 4) throw OptionError("iterations", "must be at least 4");
  if (!(warmup_fraction >= 0.0 && warmup_fraction < 1.0))
    throw OptionError("warmup_fraction", "must be in [0, 1)");
  if (!(paper_burn_in_fraction >= 0.0 && paper_burn_in_fraction < 1.0))
    throw OptionError("paper_burn_in_fraction", "must be in [0, 1)");
  if (!(target_acceptance > 0.0 && target_acceptance < 1.0))
    throw OptionError("target_acceptance", "must be in (0, 1)");
  if (!(global_proposal_probability >= 0.0 &&
        global_proposal_probability < 1.0))
    throw OptionError("global_proposal_probability", "must be in [0, 1)");
  if (!(independence_probability >= 0.0 &&
        independence_probability + global_proposal_probability < 1.0))
    throw OptionError("independence_probability",
                      "must be >= 0 and leave room for random-walk steps");
  if (!(independence_inflation > 0.0))
    throw OptionError("independence_inflation", "must be positive");
  if (!(initial_step_fraction > 0.0))
    throw OptionError("initial_step_fraction", "must be positive");
  if (!(laplace_independence_probability >= 0.0 &&
        laplace_independence_probability + global_proposal_probability < 1.0))
    throw OptionError("laplace_independence_probability",
                      "must be >= 0 and leave room for random-walk steps");
  if (!(laplace_inflation > 0.0))
    throw OptionError("laplace_inflation", "must be positive");
  if (!(laplace_burn_in_fraction >= 0.0 && laplace_burn_in_fraction < 1.0))
    throw OptionError("laplace_burn_in_fraction", "must be in [0, 1)");
  if (copula_rounds < 1) throw OptionError("copula_rounds", "must be >= 1");
  if (!(copula_warmup_fraction > 0.0 && copula_warmup_fraction < 0.9))
    throw OptionError("copula_warmup_fraction", "must be in (0, 0.9)");
  if (copula && !paper && copula_round_iterations() < 20)
    throw OptionError(
        "iterations",
        "too few for the copula sampler's warm-up: copula_warmup_fraction x "
        "iterations / copula_rounds must be at least 20 (with the defaults, "
        "iterations >= 200)");
  // A first attempt's share and a rerun's, each beside the global one.
  auto check_share = [&](double share, const char* field) {
    if (!(share >= 0.0 && copula_global_probability >= 0.0 &&
          share + copula_global_probability < 1.0))
      throw OptionError(field,
                        "must be >= 0 and leave room, with "
                        "copula_global_probability, for random-walk steps");
  };
  check_share(copula_independence_probability,
              "copula_independence_probability");
  check_share(copula_rerun_independence_probability,
              "copula_rerun_independence_probability");
  if (copula_retries < 0) throw OptionError("copula_retries", "must be >= 0");
  if (copula_early_kept < 0)
    throw OptionError("copula_early_kept", "must be >= 0");
  if (!(copula_retry_factor >= 1.0 && copula_retry_factor <= 10.0))
    throw OptionError("copula_retry_factor", "must be in [1, 10]");
  copula_proposal.Validate();
}

ChainOutput RunChain(const LogDensity& target, const Box& box,
                     const SamplerOptions& o, std::uint64_t seed,
                     const Point3* init) {
  std::mt19937_64 rng(seed);
  // Boost's ziggurat normal is several times faster than libstdc++'s polar
  // method, and its output is fixed by the engine alone.
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  const Point3 width = box.upper - box.lower;
  auto uniform_point = [&] {
    Point3 p;
    for (int d = 0; d < 3; ++d)
      p[d] = box.lower[d] + width[d] * UnitUniform(rng);
    return p;
  };

  ChainOutput out;
  const int warmup = o.warmup();
  out.draws.reserve(o.iterations - warmup);
  Point3 x;
  double lp = -INFINITY;
  int dummy = 0;
  if (init != nullptr) {
    x = *init;
    lp = CountedLogDensity(target, x, &dummy);
  }
  for (int tries = 0; !std::isfinite(lp) && tries < 1000; ++tries) {
    x = uniform_point();
    lp = CountedLogDensity(target, x, &dummy);
  }
  if (!std::isfinite(lp)) {
    out.init_failed = true;
    return out;
  }

  if (o.paper) {
    out.accepted_states.push_back(x);
    for (int i = 0; i < o.iterations; ++i) {
      const Point3 y = uniform_point();
      const double ly = CountedLogDensity(target, y, &out.nonfinite);
      ++out.proposals;
      if (std::log(UnitUniform(rng)) < ly - lp) {
        x = y;
        lp = ly;
        ++out.accepted;
        out.accepted_states.push_back(x);
      }
      out.draws.push_back(x);
    }
    return out;
  }

  Eigen::Matrix3d shape = (o.initial_step_fraction * width).asDiagonal();
  double log_scale = 0.0;
  double step = 1.0;  // exp(log_scale)
  std::vector<Point3> warm;
  warm.reserve(warmup);
  // The proposal shape is re-estimated at the end of each of three warm-up
  // windows (at 1/4, 1/2 and 3/4 of warm-up) from that window's draws.
  int window_start = 0;
  auto next_reshape = [&](int after) {
    for (int k = 1; k <= 3; ++k)
      if (warmup * k / 4 > after) return warmup * k / 4;
    return -1;
  };
  int reshape_at = next_reshape(0);
  // After warm-up, an independence proposal: a multivariate t fitted to the
  // last warm-up window, inflated so its tails cover the posterior's. When
  // the posterior is close to that shape, accepted independence moves give
  // nearly independent draws, far more ESS per iteration than a random walk.
  const double nu = 5.0;
  // chi^2 with 5 degrees of freedom as a sum of squared normals: cheaper than
  // a gamma draw with the ziggurat normal.
  auto chi2 = [&](std::mt19937_64& g) {
    double s = 0.0;
    for (int k = 0; k < 5; ++k) {
      const double z = normal(g);
      s += z * z;
    }
    return s;
  };
  Point3 ind_mean = Point3::Zero();
  Eigen::Matrix3d ind_chol = Eigen::Matrix3d::Identity();
  bool have_ind = false;
  auto ind_log_q = [&](const Point3& p) {
    const Point3 d =
        ind_chol.triangularView<Eigen::Lower>().solve(p - ind_mean);
    return -0.5 * (nu + 3.0) * std::log1p(d.squaredNorm() / nu);
  };
  double lq_x = 0.0;
  for (int i = 0; i < o.iterations; ++i) {
    if (i == warmup && o.independence_probability > 0.0 && warmup >= 40) {
      const int from = std::max(0, warmup - warmup / 4);
      const int count = warmup - from;
      for (int k = from; k < warmup; ++k) ind_mean += warm[k];
      ind_mean /= count;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int k = from; k < warmup; ++k) {
        const Point3 d = warm[k] - ind_mean;
        cov += d * d.transpose();
      }
      cov /= count - 1;
      for (int d = 0; d < 3; ++d) cov(d, d) += 1e-4 * width[d] * width[d];
      Eigen::LLT<Eigen::Matrix3d> llt(o.independence_inflation *
                                      o.independence_inflation * cov);
      if (llt.info() == Eigen::Success) {
        ind_chol = llt.matrixL();
        have_ind = true;
        lq_x = ind_log_q(x);
      }
    }
    // A mixture of symmetric kernels, each a valid MH step: mostly a
    // reflected Gaussian random walk, sometimes a uniform draw over the box,
    // which lets the chain cross flat or multi-modal posteriors; after
    // warm-up also the independence proposal, with its Hastings correction.
    const double pick = UnitUniform(rng);
    const bool independent = have_ind && pick < o.independence_probability;
    const bool global =
        !independent && pick < (have_ind ? o.independence_probability : 0.0) +
                                   o.global_proposal_probability;
    Point3 y;
    double lq_y = 0.0;
    if (independent) {
      const Point3 z(normal(rng), normal(rng), normal(rng));
      y = ind_mean + ind_chol * z * std::sqrt(nu / chi2(rng));
      lq_y = ind_log_q(y);
    } else if (global) {
      y = uniform_point();
    } else {
      const Point3 z(normal(rng), normal(rng), normal(rng));
      y = x + step * (shape * z);
      for (int d = 0; d < 3; ++d)
        y[d] = Reflect(y[d], box.lower[d], box.upper[d]);
    }
    const bool inside = (y.array() >= box.lower.array()).all() &&
                        (y.array() <= box.upper.array()).all();
    const double ly =
        inside ? CountedLogDensity(target, y, &out.nonfinite) : -INFINITY;
    const double log_alpha = ly - lp + (independent ? lq_x - lq_y : 0.0);
    const bool accept =
        log_alpha >= 0 || std::log(UnitUniform(rng)) < log_alpha;
    if (accept) {
      x = y;
      lp = ly;
      if (have_ind) lq_x = independent ? lq_y : ind_log_q(x);
    }
    if (i < warmup) {
      if (o.adapt && !global) {
        // Robbins-Monro on the acceptance indicator with gain (i+1)^-3/4
        // (two square roots: cheaper than pow, and the gains still sum to
        // infinity while their squares do not).
        const double r = std::sqrt(i + 1.0);
        log_scale +=
            ((accept ? 1.0 : 0.0) - o.target_acceptance) / (r * std::sqrt(r));
        log_scale = std::clamp(log_scale, -12.0, 3.0);
        step = std::exp(log_scale);
      }
      warm.push_back(x);
      if (o.adapt && i + 1 == reshape_at) {
        const int count = reshape_at - window_start;
        if (count >= 20) {
          Point3 mean = Point3::Zero();
          for (int k = window_start; k < reshape_at; ++k) mean += warm[k];
          mean /= count;
          Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
          for (int k = window_start; k < reshape_at; ++k) {
            const Point3 d = warm[k] - mean;
            cov += d * d.transpose();
          }
          cov /= count - 1;
          // Regularise towards a small diagonal so a stuck window does not
          // collapse the proposal.
          for (int d = 0; d < 3; ++d) cov(d, d) += 1e-4 * width[d] * width[d];
          Eigen::LLT<Eigen::Matrix3d> llt(cov);
          if (llt.info() == Eigen::Success) {
            shape = (2.38 / std::sqrt(3.0)) * Eigen::Matrix3d(llt.matrixL());
            log_scale = 0.0;
            step = 1.0;
          }
        }
        window_start = reshape_at;
        reshape_at = next_reshape(reshape_at);
      }
      continue;
    }
    ++out.proposals;
    out.accepted += accept;
    out.draws.push_back(x);
  }
  return out;
}

ChainOutput RunLaplaceChain(const LogDensity& target, const Box& box,
                            const SamplerOptions& o,
                            const LaplaceProposal& laplace,
                            std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  NormalBlock normal;
  const Point3 width = box.upper - box.lower;
  ChainOutput out;
  // The independence proposal: a Gaussian with inflation^2 times the
  // covariance (the inflation gives it the heavier tails), with a floor so
  // that a near-singular Hessian cannot collapse it. (A multivariate t
  // measured no better and cost a log1p per image.)
  Eigen::Matrix3d cov =
      o.laplace_inflation * o.laplace_inflation * laplace.covariance;
  for (int d = 0; d < 3; ++d) cov(d, d) += 1e-6 * width[d] * width[d];
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() != Eigen::Success) {
    cov = (0.1 * width).array().square().matrix().asDiagonal();
    llt.compute(cov);
  }
  const Eigen::Matrix3d chol = llt.matrixL();
  const Eigen::Matrix3d chol_inv =
      chol.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d walk =
      (2.38 / std::sqrt(3.0)) * chol / o.laplace_inflation;
  // chol_inv is lower triangular: its product on scalars. Eigen's 3x3
  // product read each image (just written element by element) back as
  // vectors, and took 2.5% more of a day's fit (perf put the Laplace
  // round's time on those loads).
  const double L00 = chol_inv(0, 0), L10 = chol_inv(1, 0), L11 = chol_inv(1, 1),
               L20 = chol_inv(2, 0), L21 = chol_inv(2, 1), L22 = chol_inv(2, 2);
  const double m0 = laplace.mean[0], m1 = laplace.mean[1], m2 = laplace.mean[2];
  auto log_gauss = [=](const Point3& p) {
    const double d0 = p[0] - m0, d1 = p[1] - m1, d2 = p[2] - m2;
    const double u0 = L00 * d0, u1 = L10 * d0 + L11 * d1,
                 u2 = L20 * d0 + L21 * d1 + L22 * d2;
    return -0.5 * (u0 * u0 + u1 * u1 + u2 * u2);
  };
  // Where the mode sits within three sd of a bound (a cleared queue's r_0 =
  // 0, an empty lane's v_n = 0), the proposal is folded back at that bound,
  // so that its mass beyond is not wasted; the folded density sums it over
  // the mirror images.
  std::array<int, 3> fold{};  // 0 none, -1 at the lower, +1 at the upper bound
  for (int d = 0; d < 3; ++d) {
    const double sd = std::sqrt(cov(d, d));
    if (laplace.mean[d] - box.lower[d] < 3.0 * sd)
      fold[d] = -1;
    else if (box.upper[d] - laplace.mean[d] < 3.0 * sd)
      fold[d] = 1;
  }
  auto mirror = [&](double y, int d) {
    const double edge = fold[d] < 0 ? box.lower[d] : box.upper[d];
    return 2.0 * edge - y;
  };
  auto log_q = [&](const Point3& p) {
    std::array<double, 8> terms;
    int count = 0;
    double top = -INFINITY;
    for (int mask = 0; mask < 8; ++mask) {
      Point3 image = p;
      bool valid = true;
      for (int d = 0; d < 3 && valid; ++d)
        if (mask & (1 << d)) {
          valid = fold[d] != 0;
          image[d] = mirror(p[d], d);
        }
      if (!valid) continue;
      terms[count] = log_gauss(image);
      top = std::max(top, terms[count++]);
    }
    if (count == 1) return top;
    double sum = 0.0;
    for (int k = 0; k < count; ++k) sum += std::exp(terms[k] - top);
    return top + std::log(sum);
  };
  auto draw_proposal = [&] {
    Point3 y =
        laplace.mean + chol * Point3(normal(rng), normal(rng), normal(rng));
    for (int d = 0; d < 3; ++d)
      if ((fold[d] < 0 && y[d] < box.lower[d]) ||
          (fold[d] > 0 && y[d] > box.upper[d]))
        y[d] = mirror(y[d], d);
    return y;
  };
  auto inside = [&](const Point3& y) {
    return (y.array() >= box.lower.array()).all() &&
           (y.array() <= box.upper.array()).all();
  };
  Point3 x;
  double lp = -INFINITY;
  int dummy = 0;
  for (int tries = 0; !std::isfinite(lp) && tries < 1000; ++tries) {
    x = tries < 500 ? draw_proposal()
                    : Point3(box.lower + width.cwiseProduct(Point3(
                                             UnitUniform(rng), UnitUniform(rng),
                                             UnitUniform(rng))));
    if (inside(x)) lp = CountedBatchDensity(target, x, &dummy);
  }
  if (!std::isfinite(lp)) {
    out.init_failed = true;
    return out;
  }
  double lq_x = log_q(x);
  const int burn_in =
      static_cast<int>(o.iterations * o.laplace_burn_in_fraction);
  out.draws.reserve(o.iterations - burn_in);
  // As the copula sampler's rounds: the random numbers of a block of
  // iterations are drawn first, in iteration order (the pick, the
  // proposal's numbers, the acceptance's exponential), and the proposals
  // that do not depend on the state (independence, global) are evaluated
  // together in SIMD lanes; only the walk steps wait for the state.
  constexpr int kAhead = 128;
  enum Kind : unsigned char { kIndependent, kGlobal, kWalk };
  Kind kind[kAhead];
  Point3 y[kAhead];  // the proposal, or a walk's normal step
  double ly[kAhead], lq[kAhead], e[kAhead];
  double b0[kAhead], b1[kAhead], b2[kAhead], bl[kAhead];
  int at[kAhead];
  boost::random::exponential_distribution<double> exponential(1.0);
  for (int first = 0; first < o.iterations; first += kAhead) {
    const int block = std::min(kAhead, o.iterations - first);
    for (int i = 0; i < block; ++i) {
      const double pick = UnitUniform(rng);
      if (pick < o.laplace_independence_probability) {
        kind[i] = kIndependent;
        y[i] = draw_proposal();
      } else if (pick < o.laplace_independence_probability +
                            o.global_proposal_probability) {
        kind[i] = kGlobal;
        const double a = UnitUniform(rng), b = UnitUniform(rng),
                     c = UnitUniform(rng);
        y[i] = box.lower + width.cwiseProduct(Point3(a, b, c));
      } else {
        kind[i] = kWalk;
        const double a = normal(rng), b = normal(rng), c = normal(rng);
        y[i] = Point3(a, b, c);
      }
      // log U of a uniform U is minus a unit exponential.
      e[i] = exponential(rng);
    }
    int batched = 0;
    for (int i = 0; i < block; ++i) {
      ly[i] = -INFINITY;
      if (kind[i] == kWalk || !inside(y[i])) continue;
      b0[batched] = y[i][0];
      b1[batched] = y[i][1];
      b2[batched] = y[i][2];
      at[batched++] = i;
    }
    target.EvaluateBatch(b0, b1, b2, batched, bl);
    for (int j = 0; j < batched; ++j)
      ly[at[j]] = CountedValue(bl[j], &out.nonfinite);
    for (int i = 0; i < block; ++i)
      if (kind[i] == kIndependent && std::isfinite(ly[i])) lq[i] = log_q(y[i]);
    for (int i = 0; i < block; ++i) {
      const bool independent = kind[i] == kIndependent;
      if (kind[i] == kWalk) {
        Point3 step = x + walk * y[i];
        for (int d = 0; d < 3; ++d)
          step[d] = Reflect(step[d], box.lower[d], box.upper[d]);
        y[i] = step;
        ly[i] = CountedBatchDensity(target, step, &out.nonfinite);
      }
      const bool finite = std::isfinite(ly[i]);
      double log_alpha = ly[i] - lp;
      if (independent && finite) log_alpha += lq_x - lq[i];
      const bool accept = finite && -e[i] < log_alpha;
      if (accept) {
        x = y[i];
        lp = ly[i];
        lq_x = independent ? lq[i] : log_q(x);
      }
      if (first + i < burn_in) continue;
      ++out.proposals;
      out.accepted += accept;
      out.draws.push_back(x);
    }
  }
  return out;
}

}  // namespace d2tsc
