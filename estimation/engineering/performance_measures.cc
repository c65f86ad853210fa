#include "estimation/engineering/performance_measures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"

namespace d2tsc {
namespace {

std::string PeriodName(double s) {
  if (s >= 86400.0) return "day";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%gmin", s / 60.0);
  return buf;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return SortedQuantile(v, p);
}

struct Accumulator {
  int lane_cycles = 0, not_fitted = 0;
  double vehicles = 0.0, delay = 0.0, demand = 0.0, capacity = 0.0;
  std::vector<double> queues;
  int with_storage = 0, spilled = 0;
};

}  // namespace

void PerformanceOptions::Validate() const {
  for (double p : periods_s)
    if (!(p > 0 && p < 86400.0))
      throw OptionError("periods_s", "each must be in (0, 86400) s");
}

std::string LevelOfService(double d, double v_c) {
  if (!std::isfinite(d)) return "-";
  if (v_c > 1.0) return "F";
  return d <= 10   ? "A"
         : d <= 20 ? "B"
         : d <= 35 ? "C"
         : d <= 55 ? "D"
         : d <= 80 ? "E"
                   : "F";
}

std::string ClockTime(double t_s, double midnight_s) {
  double t = std::fmod(t_s - midnight_s, 86400.0);
  if (t < 0) t += 86400.0;
  const long m = std::lround(t / 60.0);
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld", (m / 60) % 24, m % 60);
  return buf;
}

std::vector<PerformanceRow> ComputePerformance(
    const Intersection& x, const std::vector<LaneCycle>& cycles,
    const std::vector<LaneCycleEstimate>& estimates,
    const PerformanceOptions& o) {
  o.Validate();
  double t0 = INFINITY, t1 = -INFINITY;
  for (const LaneCycle& c : cycles) {
    t0 = std::min(t0, c.start_s);
    t1 = std::max(t1, c.start_s);
  }
  if (cycles.empty()) return {};
  // (level, group, period index, bucket) -> sums; period index
  // periods_s.size() is the day.
  using Key = std::tuple<int, std::string, int, long>;
  std::map<Key, Accumulator> acc;
  const int P = static_cast<int>(o.periods_s.size());
  const char* levels[] = {"lane", "movement", "approach", "intersection"};
  for (size_t i = 0; i < cycles.size(); ++i) {
    const LaneCycle& c = cycles[i];
    const Lane& lane = x.lanes[c.lane];
    if (!lane.signalized) continue;
    const LaneCycleEstimate& e = estimates[i];
    const bool ok = e.status == FitStatus::kOk;
    const std::string groups[] = {lane.id, lane.approach + " " + lane.movement,
                                  lane.approach, "all"};
    for (int p = 0; p <= P; ++p) {
      const long bucket =
          p == P ? 0
                 : static_cast<long>(std::floor(c.start_s / o.periods_s[p]));
      for (int l = 0; l < 4; ++l) {
        Accumulator& a = acc[{l, groups[l], p, bucket}];
        if (!ok) {
          ++a.not_fitted;
          continue;
        }
        ++a.lane_cycles;
        a.vehicles += c.cycle_flow_veh;
        a.delay += e.delay_veh_s.mean;
        a.demand += e.v_n.mean * c.cycle_s();
        a.capacity += e.v_s.mean * c.green_s;
        a.queues.push_back(e.max_queue_m.q50);
        if (std::isfinite(lane.storage_m)) {
          ++a.with_storage;
          // The Newell model caps its queue at the storage: the flag
          // says it reached it.
          a.spilled += (e.flags & kFlagAtStorage) ||
                       e.max_queue_m.q50 > lane.storage_m;
        }
      }
    }
  }
  std::vector<PerformanceRow> rows;
  for (auto& [key, a] : acc) {
    const auto& [l, group, p, bucket] = key;
    PerformanceRow r;
    r.level = levels[l];
    r.group = group;
    r.period = p == P ? "day" : PeriodName(o.periods_s[p]);
    r.start_s = p == P ? t0 : bucket * o.periods_s[p];
    r.end_s = p == P ? t1 : r.start_s + o.periods_s[p];
    r.lane_cycles = a.lane_cycles;
    r.not_fitted = a.not_fitted;
    r.vehicles = a.vehicles;
    r.delay_veh_h = a.delay / 3600.0;
    r.control_delay_s_veh = a.vehicles > 0 ? a.delay / a.vehicles : NAN;
    r.v_c = a.capacity > 0 ? a.demand / a.capacity : NAN;
    r.los = LevelOfService(r.control_delay_s_veh, r.v_c);
    r.queue_p50_m = Percentile(a.queues, 0.50);
    r.queue_p95_m = Percentile(a.queues, 0.95);
    r.queue_max_m = a.queues.empty()
                        ? NAN
                        : *std::max_element(a.queues.begin(), a.queues.end());
    r.spillback_share =
        a.with_storage ? static_cast<double>(a.spilled) / a.with_storage : NAN;
    rows.push_back(r);
  }
  // Time order within each level and group.
  std::stable_sort(rows.begin(), rows.end(),
                   [](const PerformanceRow& a, const PerformanceRow& b) {
                     return std::tie(a.period, a.start_s) <
                            std::tie(b.period, b.start_s);
                   });
  return rows;
}

void WritePerformanceCsv(const std::string& path, const std::string& header,
                         const std::vector<PerformanceRow>& rows,
                         const PerformanceOptions& o) {
  OutputFile file(path);
  std::ostream& out = file.stream();
  out << header
      << "# engineering measures (HCM conventions) from the lane-cycle "
         "estimates; point values (posterior means of delay, v_n and v_s; "
         "medians of max queue)\n"
      << "# level, group: lane (id), movement (approach and movement), "
         "approach, intersection (all); free right turns left out\n"
      << "# period: 15min, 60min or day; start_s, end_s: its bounds, s "
         "(lane-cycles counted by the start of their red); start_clock, "
         "end_clock: hh:mm\n"
      << "# lane_cycles: fitted lane-cycles in the group and period; "
         "not_fitted: those without an estimate (their delay is missing "
         "from the sums)\n"
      << "# vehicles: served (sum of cycle flows), veh; delay_veh_h: total "
         "delay, vehicle-hours\n"
      << "# control_delay_s_veh: total delay / vehicles served, s/veh; los: "
         "HCM level of service (A <= 10, B <= 20, C <= 35, D <= 55, E <= 80 "
         "s/veh, F above or when v_c > 1)\n"
      << "# v_c: arrivals over capacity, sum(v_n x cycle) / sum(v_s x "
         "green)\n"
      << "# queue_p50_m, queue_p95_m, queue_max_m: 50th and 95th percentile "
         "and largest of the lane-cycles' max queues (posterior medians), m\n"
      << "# spillback_share: share of lane-cycles whose max queue reaches "
         "the lane's storage_m (flag at_storage, or beyond it; nan where "
         "intersection.json has none)\n"
      << "level,group,period,start_s,end_s,start_clock,end_clock,lane_cycles,"
         "not_fitted,vehicles,delay_veh_h,control_delay_s_veh,los,v_c,"
         "queue_p50_m,queue_p95_m,queue_max_m,spillback_share\n";
  for (const PerformanceRow& r : rows)
    out << r.level << ',' << r.group << ',' << r.period << ','
        << FormatNumber(r.start_s) << ',' << FormatNumber(r.end_s) << ','
        << ClockTime(r.start_s, o.midnight_s) << ','
        << ClockTime(r.end_s, o.midnight_s) << ',' << r.lane_cycles << ','
        << r.not_fitted << ',' << FormatNumber(r.vehicles) << ','
        << FormatNumber(r.delay_veh_h) << ','
        << FormatNumber(r.control_delay_s_veh) << ',' << r.los << ','
        << FormatNumber(r.v_c) << ',' << FormatNumber(r.queue_p50_m) << ','
        << FormatNumber(r.queue_p95_m) << ',' << FormatNumber(r.queue_max_m)
        << ',' << FormatNumber(r.spillback_share) << '\n';
  file.Commit();
}

}  // namespace d2tsc
