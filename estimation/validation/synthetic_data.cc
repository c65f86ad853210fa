#include "estimation/validation/synthetic_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/seed_sequence.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/model/newell_model.h"
#include "estimation/model/queue_model.h"
#include "estimation/model/shockwave.h"

namespace d2tsc {

Intersection FourArmIntersection() {
  Intersection x;
  x.name = "synthetic-4arm-17-lanes";
  struct Spec {
    const char* id;
    const char* approach;
    const char* movement;
    bool signalized;
  };
  const Spec specs[] = {
      {"N_L", "N", "left", true},
      {"N_T1", "N", "through", true},
      {"N_T2", "N", "through", true},
      {"N_TR", "N", "through_right", true},
      {"S_L", "S", "left", true},
      {"S_T1", "S", "through", true},
      {"S_T2", "S", "through", true},
      {"S_TR", "S", "through_right", true},
      {"E_L1", "E", "left", true},
      {"E_L2", "E", "left", true},
      {"E_T1", "E", "through", true},
      {"E_T2", "E", "through", true},
      {"E_TR", "E", "through_right", true},
      {"W_L", "W", "left", true},
      {"W_T1", "W", "through", true},
      {"W_TR", "W", "through_right", true},
      {"W_R", "W", "right", false},
  };
  for (const Spec& s : specs) {
    Lane l;
    l.id = s.id;
    l.approach = s.approach;
    l.movement = s.movement;
    l.signalized = s.signalized;
    x.lanes.push_back(l);
  }
  auto lanes = [&](std::initializer_list<const char*> ids) {
    std::vector<int> out;
    for (const char* id : ids) out.push_back(*x.LaneIndex(id));
    return out;
  };
  x.phases = {
      {"NS_T", lanes({"N_T1", "N_T2", "N_TR", "S_T1", "S_T2", "S_TR"})},
      {"NS_L", lanes({"N_L", "S_L"})},
      {"EW_T", lanes({"E_T1", "E_T2", "E_TR", "W_T1", "W_TR"})},
      {"EW_L", lanes({"E_L1", "E_L2", "W_L"})},
  };
  x.phase_orders = {{"lag", {0, 1, 2, 3}}, {"lead", {1, 0, 3, 2}}};
  return x;
}

void SyntheticDayOptions::Validate() const {
  if (!(hours > 0.0)) throw OptionError("hours", "must be positive");
  if (!(demand_scale > 0.0))
    throw OptionError("demand_scale", "must be positive");
  noise.Validate();
}

namespace {

// Time-of-day demand multiplier: night trough, morning and evening peaks.
double DemandProfile(double t_s) {
  const double h = std::fmod(t_s / 3600.0, 24.0);
  auto bump = [&](double c, double w) {
    return std::exp(-std::pow((h - c) / w, 2));
  };
  return 0.25 + 1.0 * bump(8.0, 1.2) + 0.9 * bump(17.5, 1.5) +
         0.35 * bump(12.5, 2.5);
}

double BaseRate(const Lane& l) {
  double r = l.movement == "left"      ? 0.075
             : l.movement == "through" ? 0.13
                                       : 0.11;
  if (l.approach == "E" || l.approach == "W") r *= 0.85;
  return r;
}

bool IsPeak(double t_s) {
  const double h = std::fmod(t_s / 3600.0, 24.0);
  return (h >= 7.0 && h < 9.5) || (h >= 16.5 && h < 19.0);
}

}  // namespace

SyntheticDaySummary WriteSyntheticDay(const Intersection& x,
                                      const SyntheticDayOptions& o,
                                      const std::string& dir) {
  o.Validate();
  std::filesystem::create_directories(dir);
  SyntheticDaySummary summary;
  const double end_s = o.start_s + o.hours * 3600.0;
  const TimingLimits& lim = x.limits;
  const int P = x.phases_per_cycle();

  // 1. Timing: cycle length and splits follow the demand of each phase.
  DetectorLog log;
  log.counts.resize(x.lanes.size());
  log.flows.resize(x.lanes.size());
  for (double t = o.start_s; t < end_s;) {
    CycleTiming c;
    c.start_s = t;
    const bool peak = IsPeak(t);
    c.cycle_s = peak ? 140.0 : 110.0;
    c.phase_order = peak ? 1 : 0;
    c.yellow_s = lim.yellow_s;
    c.all_red_s = lim.all_red_s;
    const double effective = c.cycle_s - x.lost_time_s();
    std::vector<double> demand(P, 0.0);
    for (int p = 0; p < P; ++p)
      for (int l : x.phases[x.phase_orders[c.phase_order].phases[p]].lanes)
        demand[p] = std::max(demand[p], BaseRate(x.lanes[l]));
    double total = 0.0;
    for (double d : demand) total += d;
    double used = 0.0;
    for (int p = 0; p < P; ++p) {
      double g =
          std::max(lim.min_green_s, std::round(effective * demand[p] / total));
      if (p == P - 1) g = effective - used;
      c.green_s.push_back(g);
      used += g;
    }
    log.cycles.push_back(c);
    t += c.cycle_s;
  }
  summary.cycles = static_cast<int>(log.cycles.size());

  // 2. Lane-cycle geometry exactly as the estimator will build it.
  LaneCycleSummary lcs;
  std::vector<LaneCycle> cycles = BuildLaneCycles(x, log, 0.5, &lcs);
  summary.lane_cycles = static_cast<int>(cycles.size());

  // 3. Per lane, theta per cycle and the model's counts and departures.
  GpFactorCache cache(o.noise);
  OutputFile truth(dir + "/truth_lane_cycles.csv");
  truth << "# d2tsc " << D2TSC_VERSION << " synth seed=" << o.seed
        << ": model truth (the generating theta) per lane-cycle\n"
        << "# max_queue_m and delay_veh_s: the shockwave formulas at the true "
           "theta\n"
        << "# cleared: 1 when the queue cleared in the cycle (validate's "
           "regimes)\n"
        << "lane,cycle_start_s,red_s,green_s,v_n_veh_s,v_s_veh_s,"
        << (o.newell ? "r0_veh" : "xi0_veh")
        << ",cycle_flow_veh,max_queue_m,delay_veh_s,oversaturated,cleared\n";
  const double dt = x.count_interval_s;
  OutputFile counts(dir + "/counts.csv");
  counts << "time_s,lane,count_veh\n";
  std::vector<std::vector<double>> count_grid(x.lanes.size());
  const int samples = static_cast<int>(std::floor((end_s - o.start_s) / dt));
  std::vector<std::vector<double>> cum_departures(
      x.lanes.size());  // per sample
  std::vector<double> sat_rate(x.lanes.size());
  for (size_t l = 0; l < x.lanes.size(); ++l) {
    std::mt19937_64 lane_rng(StreamSeed({o.seed, l, 0xfdULL}));
    sat_rate[l] =
        (x.lanes[l].movement == "left" ? 0.45 : 0.52) +
        0.04 * std::uniform_real_distribution<double>(-1, 1)(lane_rng);
  }
  for (size_t l = 0; l < x.lanes.size(); ++l) {
    const Lane& lane = x.lanes[l];
    count_grid[l].assign(samples, 0.0);
    cum_departures[l].assign(samples + 1, 0.0);
    std::mt19937_64 rng(StreamSeed({o.seed, l, 1}));
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<double> noise_free(samples, 0.0);
    if (!lane.signalized) {
      // Free right turn: a light random count, flows at the arrival rate.
      for (int i = 0; i < samples; ++i) {
        const double rate =
            o.demand_scale * BaseRate(lane) * DemandProfile(o.start_s + i * dt);
        count_grid[l][i] = std::poisson_distribution<int>(rate * 8.0)(rng);
        cum_departures[l][i + 1] = cum_departures[l][i] + rate * dt;
      }
      continue;
    }
    double residual = 0.0;
    double departed = 0.0;
    double prev_departures = NAN;
    int sample = 0;
    NewellLane newell_lane = NewellLaneOf(lane, o.halt_time_s);
    // Without a storage length, the estimator's default box of r_0.
    if (!std::isfinite(lane.storage_m)) newell_lane.storage_m = 1000.0;
    for (LaneCycle& c : cycles) {
      if (c.lane != static_cast<int>(l)) continue;
      const double mid = c.start_s + 0.5 * c.cycle_s();
      Theta th;
      th.v_n = o.demand_scale * BaseRate(lane) * DemandProfile(mid) *
               std::exp(0.15 * normal(rng));
      if (o.poisson_arrivals)
        th.v_n = std::poisson_distribution<int>(th.v_n * c.cycle_s())(rng) /
                 c.cycle_s();
      th.v_s = std::max(th.v_n + 0.05, sat_rate[l] + 0.01 * normal(rng));
      const double Tg = c.green_s, Tr = c.red_s;
      // The model's counts, cumulative departures and queue and delay.
      std::function<double(double)> count, departures;
      double max_queue = 0.0, delay = 0.0;
      bool over = false;
      std::optional<QueueModel> paper;
      std::optional<NewellModel> newell;
      if (o.newell) {
        th.xi0 = residual;  // r_0, vehicles: the storage bounds it
        newell.emplace(newell_lane,
                       NewellCycle{Tr, Tg, c.prev_green_s, prev_departures},
                       NewellTheta{th.v_n, th.v_s, th.xi0});
        const NewellQueueDelay qd = newell->QueueDelay();
        c.cycle_flow_veh = qd.departures_veh;
        residual = qd.end_residual_veh;
        max_queue = qd.max_queue_m;
        delay = qd.delay_veh_s;
        over = qd.oversaturated;
        count = [&](double t) { return newell->Count(t); };
        departures = [&](double t) { return newell->Departures(t); };
      } else {
        th.xi0 = std::min(residual, lane.capacity_veh());
        c.cycle_flow_veh = DischargedFlow(th, Tr, Tg);
        residual =
            std::max(0.0, th.xi0 + th.v_n * c.cycle_s() - c.cycle_flow_veh);
        paper.emplace(
            CycleGeometry{Tr, Tg, c.cycle_flow_veh, lane.capacity_veh(),
                          lane.fd.starting_wave_time_s},
            th);
        const QueueDelay qd = ShockwaveQueueDelay(th, Tr, c.cycle_s(), lane);
        max_queue = qd.max_queue_m;
        delay = qd.delay_veh_s;
        over = qd.oversaturated;
        count = [&](double t) { return paper->Count(t); };
        departures = [&](double t) { return paper->Departures(t); };
      }
      prev_departures = c.cycle_flow_veh;
      truth << lane.id << ',' << FormatNumber(c.start_s) << ','
            << FormatNumber(Tr) << ',' << FormatNumber(Tg) << ','
            << FormatNumber(th.v_n) << ',' << FormatNumber(th.v_s) << ','
            << FormatNumber(th.xi0) << ',' << FormatNumber(c.cycle_flow_veh)
            << ',' << FormatNumber(max_queue) << ',' << FormatNumber(delay)
            << ',' << over << ',' << !over << '\n';
      // Samples inside this cycle.
      std::vector<double> t_rel;
      std::vector<int> idx;
      while (sample < samples && o.start_s + sample * dt < c.start_s) {
        cum_departures[l][sample + 1] = departed;
        ++sample;
      }
      while (sample < samples && o.start_s + sample * dt < c.end_s()) {
        const double tr = o.start_s + sample * dt - c.start_s;
        t_rel.push_back(tr);
        idx.push_back(sample);
        noise_free[sample] = count(tr);
        cum_departures[l][sample + 1] =
            departed + departures(std::min(tr + dt, c.cycle_s()));
        ++sample;
      }
      departed += departures(c.cycle_s());
      if (t_rel.empty()) continue;
      const GpFactor& f = cache.Get(t_rel);
      Eigen::VectorXd z(t_rel.size());
      for (int i = 0; i < z.size(); ++i) z[i] = normal(rng);
      const Eigen::VectorXd e = f.cholesky() * z;
      for (size_t i = 0; i < idx.size(); ++i)
        count_grid[l][idx[i]] =
            std::clamp(std::round(noise_free[idx[i]] + e[i]), 0.0,
                       std::floor(lane.capacity_veh()));
    }
    for (; sample < samples; ++sample) cum_departures[l][sample + 1] = departed;
  }
  for (int i = 0; i < samples; ++i)
    for (size_t l = 0; l < x.lanes.size(); ++l) {
      counts << FormatNumber(o.start_s + i * dt) << ',' << x.lanes[l].id << ','
             << count_grid[l][i] << '\n';
      ++summary.count_rows;
    }

  // 4. Flows: rounded cumulative departures differenced per interval, so the
  // integer flows add up to the rounded total.
  OutputFile flows(dir + "/flows.csv");
  flows << "interval_start_s,lane,flow_veh\n";
  const int per_interval =
      static_cast<int>(std::llround(x.flow_interval_s / dt));
  for (int k = 0; (k + 1) * per_interval <= samples; ++k)
    for (size_t l = 0; l < x.lanes.size(); ++l) {
      const double a = std::round(cum_departures[l][k * per_interval]);
      const double b = std::round(cum_departures[l][(k + 1) * per_interval]);
      flows << FormatNumber(o.start_s + k * x.flow_interval_s) << ','
            << x.lanes[l].id << ',' << b - a << '\n';
      ++summary.flow_rows;
    }

  OutputFile timing(dir + "/timing.csv");
  const std::vector<std::string> h = TimingHeader(P);
  for (size_t i = 0; i < h.size(); ++i) timing << (i ? "," : "") << h[i];
  timing << '\n';
  for (const CycleTiming& c : log.cycles) {
    timing << FormatNumber(c.start_s) << ',' << FormatNumber(c.cycle_s) << ','
           << x.phase_orders[c.phase_order].id;
    for (double g : c.green_s) timing << ',' << FormatNumber(g);
    timing << ',' << FormatNumber(c.yellow_s) << ','
           << FormatNumber(c.all_red_s) << '\n';
  }
  OutputFile json(dir + "/intersection.json");
  json << IntersectionToJson(x);
  // Every file checked and renamed only now: a failed run leaves none.
  for (OutputFile* f : {&truth, &counts, &flows, &timing, &json}) f->Commit();
  return summary;
}

}  // namespace d2tsc
