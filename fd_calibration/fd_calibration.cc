#include "fd_calibration/fd_calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlopt.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/inference/parallel_for.h"
#include "estimation/inference/seed_sequence.h"
#include "estimation/io/input_error.h"

namespace d2tsc {

void FdCalibrationOptions::Validate() const {
  objective.Validate();
  gp.Validate();
  fit.Validate();
  ceres.Validate();
  auto range = [](double lo, double hi, const char* lo_name) {
    if (!(lo > 0 && hi > lo))
      throw OptionError(lo_name, "must be positive and below its maximum");
  };
  range(jam_spacing_min_m, jam_spacing_max_m, "jam_spacing_min_m");
  range(wave_speed_min_m_s, wave_speed_max_m_s, "wave_speed_min_m_s");
  range(free_speed_min_m_s, free_speed_max_m_s, "free_speed_min_m_s");
  if (global_evaluations < 0)
    throw OptionError("global_evaluations", "must be >= 0");
  if (local_evaluations < 1)
    throw OptionError("local_evaluations", "must be at least 1");
  if (!(local_xtol_rel > 0))
    throw OptionError("local_xtol_rel", "must be positive");
  if (rounds < 1) throw OptionError("rounds", "must be at least 1");
  if (!(round_tolerance > 0))
    throw OptionError("round_tolerance", "must be positive");
  if (min_cap_cycles < 1)
    throw OptionError("min_cap_cycles", "must be at least 1");
  if (min_free_samples < 1)
    throw OptionError("min_free_samples", "must be at least 1");
  if (!(bound_margin >= 0 && bound_margin < 0.5))
    throw OptionError("bound_margin", "must be in [0, 0.5)");
  if (!(max_interval_share > 0))
    throw OptionError("max_interval_share", "must be positive");
  if (bootstrap < 0) throw OptionError("bootstrap", "must be >= 0");
  if (threads < 0) throw OptionError("threads", "must be >= 0 (0 = all)");
}

const char* FdParameterName(int p) {
  return p == 0 ? "jam spacing" : p == 1 ? "t^S" : "free speed";
}

const char* FdParameterStatusName(FdParameterStatus s) {
  switch (s) {
    case FdParameterStatus::kIdentified:
      return "identified";
    case FdParameterStatus::kTooFewData:
      return "too_few_data";
    case FdParameterStatus::kAtBound:
      return "at_bound";
    case FdParameterStatus::kNoGain:
      return "no_gain";
    case FdParameterStatus::kNotIdentifiable:
      return "not_identifiable";
  }
  return "unknown";
}

bool ParseFdParameterStatus(const std::string& name, FdParameterStatus* s) {
  for (FdParameterStatus v :
       {FdParameterStatus::kIdentified, FdParameterStatus::kTooFewData,
        FdParameterStatus::kAtBound, FdParameterStatus::kNoGain,
        FdParameterStatus::kNotIdentifiable})
    if (name == FdParameterStatusName(v)) {
      *s = v;
      return true;
    }
  return false;
}

std::string FdCalibrationSummary::ToString() const {
  std::ostringstream s;
  s << "lanes " << lanes << "; calibrated jam spacing "
    << calibrated_jam_spacing << ", t^S " << calibrated_starting_wave
    << ", free speed " << calibrated_free_speed << "; Ceres failures "
    << ceres_failures << "; NLopt failures " << nlopt_failures << "; "
    << seconds << " s";
  return s.str();
}

namespace {

constexpr int kJam = 0, kWave = 1, kFree = 2;

double Get(const FundamentalDiagram& fd, int p) {
  return p == kJam    ? fd.jam_spacing_m
         : p == kWave ? fd.starting_wave_time_s
                      : fd.free_speed_m_s;
}
void Set(FundamentalDiagram* fd, int p, double v) {
  (p == kJam    ? fd->jam_spacing_m
   : p == kWave ? fd->starting_wave_time_s
                : fd->free_speed_m_s) = v;
}

// Search box of the three parameters for a lane.
struct Box {
  double lo[3], hi[3];
};
Box SearchBox(const FdCalibrationOptions& o, double range_m) {
  return {{o.jam_spacing_min_m, range_m / o.wave_speed_max_m_s,
           o.free_speed_min_m_s},
          {o.jam_spacing_max_m, range_m / o.wave_speed_min_m_s,
           o.free_speed_max_m_s}};
}

// One FD fit with thetas held: the free parameters scaled by the prior.
struct FdFit {
  const FdObjective* objective;
  const std::vector<int>* weights;
  FundamentalDiagram base;
  std::vector<int> free;
  std::vector<double> scale;
  int evaluations = 0;

  FundamentalDiagram At(const std::vector<double>& x) const {
    FundamentalDiagram fd = base;
    for (size_t i = 0; i < free.size(); ++i) Set(&fd, free[i], x[i] * scale[i]);
    return fd;
  }
  static double Eval(const std::vector<double>& x, std::vector<double>&,
                     void* data) {
    auto* f = static_cast<FdFit*>(data);
    ++f->evaluations;
    const double v = f->objective->Evaluate(f->At(x), f->weights).total();
    return std::isfinite(v) ? v : HUGE_VAL;
  }
};

const char* NloptResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval_reached";
    case nlopt::FTOL_REACHED:
      return "ftol_reached";
    case nlopt::XTOL_REACHED:
      return "xtol_reached";
    case nlopt::MAXEVAL_REACHED:
      return "maxeval_reached";
    case nlopt::MAXTIME_REACHED:
      return "maxtime_reached";
    default:
      return "failure";
  }
}

// Minimises the objective over `free` from `start`; global first when asked.
// Returns the fitted FD; `result` gets the local run's NLopt result and
// `failures` counts runs that threw (the best point so far is kept).
FundamentalDiagram FitFd(const FdObjective& objective,
                         const FundamentalDiagram& start,
                         const std::vector<int>& free, const Box& box,
                         const std::vector<int>* weights, bool global,
                         const FdCalibrationOptions& o, std::string* result,
                         int* evaluations, int* failures) {
  if (free.empty()) return start;
  FdFit fit{&objective, weights, start, free, {}, 0};
  const unsigned n = static_cast<unsigned>(free.size());
  std::vector<double> lo(n), hi(n), x(n);
  for (unsigned i = 0; i < n; ++i) {
    const int p = free[i];
    fit.scale.push_back(Get(start, p));
    lo[i] = box.lo[p] / fit.scale[i];
    hi[i] = box.hi[p] / fit.scale[i];
    x[i] = std::clamp(1.0, lo[i], hi[i]);
  }
  double f = 0.0;
  auto run = [&](nlopt::algorithm a, int maxeval, std::string* name) {
    nlopt::opt opt(a, n);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(&FdFit::Eval, &fit);
    opt.set_maxeval(maxeval);
    if (a == nlopt::LN_BOBYQA) opt.set_xtol_rel(o.local_xtol_rel);
    std::vector<double> y = x;
    try {
      const nlopt::result r = opt.optimize(y, f);
      if (name) *name = NloptResultName(r);
      x = y;
    } catch (const std::exception& e) {
      ++*failures;
      if (name) *name = std::string("failure: ") + e.what();
    }
  };
  if (global && o.global_evaluations > 0)
    run(nlopt::GN_DIRECT_L, o.global_evaluations, nullptr);
  run(nlopt::LN_BOBYQA, o.local_evaluations, result);
  *evaluations += fit.evaluations;
  return fit.At(x);
}

// Refits every cycle's theta under `fd` with the Ceres smoothed fit.
void RefitThetas(FdObjective* objective, const Lane& lane,
                 const FundamentalDiagram& fd, const FdCalibrationOptions& o,
                 int* failures) {
  Lane l = lane;
  l.fd = fd;
  for (int c = 0; c < objective->cycles(); ++c) {
    const FdCycle& fc = objective->fd_cycles()[c];
    const CeresFitResult r =
        FitLaneCycleCeres(*fc.cycle, l, *fc.factor, o.fit.bounds, o.ceres);
    if (r.usable)
      objective->set_theta(c, r.theta);
    else
      ++*failures;
  }
}

double Rmse(const FdObjectiveTerms& t) {
  return t.count_samples > 0 ? std::sqrt(t.count_sse / t.count_samples) : NAN;
}

LaneFdCalibration CalibrateLane(const Intersection& x, int lane_index,
                                const std::vector<const LaneCycle*>& cycles,
                                const std::vector<std::optional<Theta>>& start,
                                const FdCalibrationOptions& o) {
  const Lane& lane = x.lanes[lane_index];
  LaneFdCalibration r;
  r.lane = lane.id;
  r.detection_range_m = lane.detection_range_m;
  GpFactorCache cache(o.gp);
  std::vector<FdCycle> fcs;
  for (const LaneCycle* c : cycles) fcs.push_back({c, &cache.Get(c->t_s), {}});
  FdObjective objective(lane, std::move(fcs), o.objective);
  r.cycles = objective.cycles();

  const FundamentalDiagram prior = lane.fd;
  bool all_started = true;
  for (int c = 0; c < r.cycles; ++c) {
    if (start[c])
      objective.set_theta(c, *start[c]);
    else
      all_started = false;
  }
  if (!all_started) RefitThetas(&objective, lane, prior, o, &r.ceres_failures);
  const FdObjectiveTerms at_start = objective.Evaluate(prior);
  r.cap_cycles = at_start.cap_cycles;
  // The misfit to beat: thetas refit under the prior by the same Ceres fit
  // that follows every FD fit, so before and after compare like with like
  // (an infer run's posterior means are not that fit's optimum).
  FdObjective at_prior_fit = objective;
  if (all_started)
    RefitThetas(&at_prior_fit, lane, prior, o, &r.ceres_failures);
  const FdObjectiveTerms at_prior = at_prior_fit.Evaluate(prior);
  r.count_rmse_prior = Rmse(at_prior);
  r.objective_prior = at_prior.total();

  FdParameterEstimate* est[3] = {&r.jam_spacing_m, &r.starting_wave_time_s,
                                 &r.free_speed_m_s};
  for (int p = 0; p < 3; ++p) {
    est[p]->prior = est[p]->value = Get(prior, p);
    est[p]->status = FdParameterStatus::kTooFewData;
  }
  std::vector<int> free;
  std::ostringstream note;
  if (at_start.cap_cycles >= o.min_cap_cycles) {
    free.push_back(kJam);
    free.push_back(kWave);
  } else {
    note << "jam spacing and t^S kept: " << at_start.cap_cycles
         << " cycles reach N_cap (need " << o.min_cap_cycles << "); ";
  }
  if (at_start.free_samples >= o.min_free_samples) {
    free.push_back(kFree);
  } else {
    note << "free speed kept: " << at_start.free_samples
         << " free-flow samples (need " << o.min_free_samples << "); ";
  }

  const Box box = SearchBox(o, lane.detection_range_m);
  // Block descent over `params` from `base`: the prior, with any parameter
  // held at a search bound held there.
  FundamentalDiagram base = prior;
  bool held = false;  // base holds a parameter at a bound
  auto fit_rounds = [&](const std::vector<int>& params) {
    FundamentalDiagram fd = base;
    r.converged = false;
    for (r.rounds = 1; r.rounds <= o.rounds; ++r.rounds) {
      const FundamentalDiagram next =
          FitFd(objective, fd, params, box, nullptr, /*global=*/r.rounds == 1,
                o, &r.nlopt_result, &r.evaluations, &r.nlopt_failures);
      double moved = 0.0;
      for (int p : params)
        moved = std::max(moved, std::abs(Get(next, p) / Get(fd, p) - 1.0));
      fd = next;
      r.last_move = moved;
      RefitThetas(&objective, lane, fd, o, &r.ceres_failures);
      if (moved < o.round_tolerance) {
        r.converged = true;
        break;
      }
    }
    r.rounds = std::min(r.rounds, o.rounds);
    return fd;
  };
  FundamentalDiagram fd = prior;
  auto record = [&](int p, FdParameterStatus status) {
    est[p]->status = status;
    est[p]->fitted = Get(fd, p);
    note << FdParameterStatusName(status) << ": " << FdParameterName(p) << " "
         << Get(fd, p) << "; ";
  };
  // Sends the parameters of `free` that `bad` picks back to the prior with
  // `status` and refits the rest; false when none was picked.
  auto drop = [&](FdParameterStatus status, auto bad) {
    std::vector<int> keep;
    for (int p : free) {
      if (bad(p))
        record(p, status);
      else
        keep.push_back(p);
    }
    if (keep.size() == free.size()) return false;
    free = keep;
    if (free.empty()) {
      fd = base;
      if (!held) objective = at_prior_fit;
    } else {
      fd = fit_rounds(free);
    }
    return true;
  };
  auto at_bound = [&](int p) {
    const double margin = o.bound_margin * (box.hi[p] - box.lo[p]);
    return Get(fd, p) <= box.lo[p] + margin || Get(fd, p) >= box.hi[p] - margin;
  };
  if (!free.empty()) fd = fit_rounds(free);
  // A bound hit is no calibration. When every fitted parameter hits one the
  // fit says nothing and the lane keeps its prior; otherwise the hits stay
  // at their bound (the data push them there; the prior would sit further
  // off, and the others were fitted with them there), reported as such.
  if (!free.empty() && std::all_of(free.begin(), free.end(), at_bound)) {
    drop(FdParameterStatus::kAtBound, [](int) { return true; });
  } else if (!free.empty()) {
    std::vector<int> keep;
    for (int p : free) {
      if (at_bound(p)) {
        record(p, FdParameterStatus::kAtBound);
        est[p]->value = Get(fd, p);
        Set(&base, p, Get(fd, p));
        held = true;
      } else {
        keep.push_back(p);
      }
    }
    free = keep;
  }
  // A fit that does not lower the misfit is no calibration.
  if (!free.empty() && !(objective.Evaluate(fd).total() < r.objective_prior)) {
    base = prior;
    held = false;
    for (int p = 0; p < 3; ++p)
      if (est[p]->status == FdParameterStatus::kAtBound) {
        est[p]->status = FdParameterStatus::kNoGain;
        est[p]->value = est[p]->prior;
      }
    drop(FdParameterStatus::kNoGain, [](int) { return true; });
  }

  // Bootstrap over cycles: local refits from the estimate, thetas held.
  std::vector<std::vector<double>> boot(3);
  auto bootstrap = [&] {
    for (auto& b : boot) b.clear();
    if (free.empty() || o.bootstrap <= 0 || r.cycles == 0) return;
    std::vector<int> weights(r.cycles);
    for (int b = 0; b < o.bootstrap; ++b) {
      std::mt19937_64 rng(
          StreamSeed({o.seed, static_cast<std::uint64_t>(lane_index),
                      static_cast<std::uint64_t>(b)}));
      std::uniform_int_distribution<int> pick(0, r.cycles - 1);
      std::fill(weights.begin(), weights.end(), 0);
      for (int i = 0; i < r.cycles; ++i) ++weights[pick(rng)];
      int evals = 0;
      const FundamentalDiagram bfd =
          FitFd(objective, fd, free, box, &weights, /*global=*/false, o,
                nullptr, &evals, &r.nlopt_failures);
      for (int p : free) boot[p].push_back(Get(bfd, p));
    }
  };
  bootstrap();
  auto too_wide = [&](int p) {
    if (boot[p].empty()) return false;
    const PosteriorSummary s = Summarize(boot[p]);
    return s.q95 - s.q05 > o.max_interval_share * (box.hi[p] - box.lo[p]);
  };
  if (drop(FdParameterStatus::kNotIdentifiable, too_wide)) {
    // What is left is refitted; a bound hit now is reported, not chased.
    for (int p : free)
      if (at_bound(p)) est[p]->status = FdParameterStatus::kAtBound;
    bootstrap();
  }
  r.note = note.str();
  if (free.empty()) r.rounds = 0, r.converged = false, r.last_move = NAN;

  r.fd = fd;
  const FdObjectiveTerms fitted = objective.Evaluate(fd);
  r.count_rmse = Rmse(fitted);
  r.objective = fitted.total();
  r.capacity_cycles = fitted.capacity_cycles;
  r.free_samples = fitted.free_samples;
  r.capacity_veh_s = TriangularCapacity(fd, lane.detection_range_m);
  r.prior_capacity_veh_s = TriangularCapacity(prior, lane.detection_range_m);
  {
    std::vector<double> vs;
    for (const FdCycle& c : objective.fd_cycles()) {
      const QueueModel m({c.cycle->red_s, c.cycle->green_s,
                          std::max(0.0, c.cycle->cycle_flow_veh),
                          lane.detection_range_m * fd.jam_density_veh_m(),
                          fd.starting_wave_time_s},
                         c.theta);
      if (m.tau() >= o.objective.min_discharge_s) vs.push_back(c.theta.v_s);
    }
    r.median_v_s = vs.empty() ? NAN : Summarize(vs).q50;
  }
  for (int p : free) {
    FdParameterEstimate& e = *est[p];
    if (e.status == FdParameterStatus::kAtBound) {
      e.value = e.fitted = Get(fd, p);
      continue;
    }
    e.status = FdParameterStatus::kIdentified;
    e.calibrated = true;
    e.value = e.fitted = Get(fd, p);
    if (boot[p].empty()) continue;
    const PosteriorSummary s = Summarize(boot[p]);
    e.sd = s.sd;
    e.boot_bias = s.q50 - e.value;
    e.lo90 = std::max(box.lo[p], e.value - (s.q50 - s.q05));
    e.hi90 = std::min(box.hi[p], e.value + (s.q95 - s.q50));
  }
  return r;
}

}  // namespace

FdCalibrationResult CalibrateFundamentalDiagrams(
    const Intersection& x, const std::vector<LaneCycle>& cycles,
    const FdCalibrationOptions& o,
    const std::vector<std::optional<Theta>>* start) {
  o.Validate();
  if (start && start->size() != cycles.size())
    throw OptionError("start", "must hold one entry per lane-cycle");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> lanes;
  for (int l = 0; l < static_cast<int>(x.lanes.size()); ++l)
    if (x.lanes[l].signalized) lanes.push_back(l);
  std::vector<std::vector<const LaneCycle*>> by_lane(x.lanes.size());
  std::vector<std::vector<std::optional<Theta>>> start_by_lane(x.lanes.size());
  for (size_t i = 0; i < cycles.size(); ++i) {
    const LaneCycle& c = cycles[i];
    if (PrecheckLaneCycle(c, o.fit) != FitStatus::kOk) continue;
    by_lane[c.lane].push_back(&c);
    start_by_lane[c.lane].push_back(start ? (*start)[i] : std::nullopt);
  }
  FdCalibrationResult result;
  result.lanes.resize(lanes.size());
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1u, std::thread::hardware_concurrency());
  ParallelFor(static_cast<int>(lanes.size()), threads, [&](int i) {
    const int l = lanes[i];
    result.lanes[i] = CalibrateLane(x, l, by_lane[l], start_by_lane[l], o);
  });
  FdCalibrationSummary& s = result.summary;
  s.lanes = static_cast<int>(result.lanes.size());
  for (const LaneFdCalibration& r : result.lanes) {
    s.calibrated_jam_spacing += r.jam_spacing_m.calibrated;
    s.calibrated_starting_wave += r.starting_wave_time_s.calibrated;
    s.calibrated_free_speed += r.free_speed_m_s.calibrated;
    s.ceres_failures += r.ceres_failures;
    s.nlopt_failures += r.nlopt_failures;
  }
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  return result;
}

bool FdWorseOnHoldout(const LaneFdCalibration& r) {
  return r.holdout_cycles > 0 && std::isfinite(r.holdout_count_rmse) &&
         std::isfinite(r.holdout_count_rmse_prior) &&
         r.holdout_count_rmse >
             (1 + kFdHoldoutSameShare) * r.holdout_count_rmse_prior;
}

bool FdAnyCalibrated(const LaneFdCalibration& r) {
  return r.jam_spacing_m.calibrated || r.starting_wave_time_s.calibrated ||
         r.free_speed_m_s.calibrated;
}

void EvaluateFdOnHoldout(const Intersection& x,
                         const std::vector<LaneCycle>& holdout,
                         const FdCalibrationOptions& o,
                         FdCalibrationResult* result) {
  o.Validate();
  std::vector<std::vector<const LaneCycle*>> by_lane(x.lanes.size());
  for (const LaneCycle& c : holdout)
    if (PrecheckLaneCycle(c, o.fit) == FitStatus::kOk)
      by_lane[c.lane].push_back(&c);
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1u, std::thread::hardware_concurrency());
  ParallelFor(static_cast<int>(result->lanes.size()), threads, [&](int i) {
    LaneFdCalibration& r = result->lanes[i];
    const auto l = x.LaneIndex(r.lane);
    if (!l) return;
    const Lane& lane = x.lanes[*l];
    GpFactorCache cache(o.gp);
    std::vector<FdCycle> fcs;
    for (const LaneCycle* c : by_lane[*l])
      fcs.push_back({c, &cache.Get(c->t_s), {}});
    FdObjective objective(lane, std::move(fcs), o.objective);
    r.holdout_cycles = objective.cycles();
    if (r.holdout_cycles == 0) return;
    int failures = 0;
    RefitThetas(&objective, lane, lane.fd, o, &failures);
    r.holdout_count_rmse_prior = Rmse(objective.Evaluate(lane.fd));
    RefitThetas(&objective, lane, r.fd, o, &failures);
    r.holdout_count_rmse = Rmse(objective.Evaluate(r.fd));
    r.ceres_failures += failures;
  });
}

}  // namespace d2tsc
