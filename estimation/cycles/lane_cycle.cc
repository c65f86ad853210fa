#include "estimation/cycles/lane_cycle.h"

#include <algorithm>
#include <cmath>

namespace d2tsc {
namespace {

// A stretch of one lane's time line: a lane-cycle or uncovered time.
struct Segment {
  double start_s, end_s;
  int lane_cycle;  // index into the output, -1 for uncovered time
};

// Count at the latest sample at or before t (the first sample before any).
double CountAt(const CountSeries& s, double t) {
  if (s.time_s.empty()) return 0.0;
  auto it = std::upper_bound(s.time_s.begin(), s.time_s.end(), t);
  if (it == s.time_s.begin()) return s.count_veh.front();
  return s.count_veh[it - s.time_s.begin() - 1];
}

double MaxCount(const CountSeries& s, double from, double to) {
  auto lo = std::lower_bound(s.time_s.begin(), s.time_s.end(), from);
  auto hi = std::lower_bound(s.time_s.begin(), s.time_s.end(), to);
  double m = 0.0;
  for (auto it = lo; it != hi; ++it)
    m = std::max(m, s.count_veh[it - s.time_s.begin()]);
  return m;
}

void SplitLaneFlows(int lane, const Intersection& x, const DetectorLog& log,
                    std::vector<LaneCycle>* cycles,
                    const std::vector<int>& lane_cycle_ids, FlowSplit split,
                    LaneCycleSummary* summary) {
  const auto& flows = log.flows[lane];
  const CountSeries& counts = log.counts[lane];
  if (flows.empty()) return;
  const double dt = x.flow_interval_s;
  // Segments covering [first interval start, last interval end).
  std::vector<Segment> segs;
  double cursor = flows.front().start_s;
  const double horizon = flows.back().start_s + dt;
  for (int id : lane_cycle_ids) {
    const LaneCycle& c = (*cycles)[id];
    if (c.end_s() <= cursor || c.start_s >= horizon) continue;
    if (c.start_s > cursor) segs.push_back({cursor, c.start_s, -1});
    segs.push_back({c.start_s, c.end_s(), id});
    cursor = std::max(cursor, c.end_s());
  }
  if (cursor < horizon) segs.push_back({cursor, horizon, -1});

  std::vector<double> covered(cycles->size(), 0.0);
  size_t first = 0;
  for (const FlowInterval& fi : flows) {
    const double lo = fi.start_s, hi = fi.start_s + dt;
    while (first < segs.size() && segs[first].end_s <= lo) ++first;
    // With kGreenShare a cycle cut by the interval's edge gives the
    // interval the share of its green inside it: a stop-line detector
    // counts its departures in its green (with 180-s cycles and 300-s
    // intervals, time shares can move a third of a saturated green's
    // discharge into the neighbouring cycle). Time no lane-cycle covers
    // keeps its time share.
    struct Part {
      size_t seg;
      double share, a, mT, overlap, departing;
    };
    std::vector<Part> parts;
    double sum_a = 0.0, sum_m = 0.0, sum_departing = 0.0, sum_overlap = 0.0;
    for (size_t i = first; i < segs.size() && segs[i].start_s < hi; ++i) {
      const Segment& s = segs[i];
      const double overlap = std::min(hi, s.end_s) - std::max(lo, s.start_s);
      if (overlap <= 0) continue;
      const double len = s.end_s - s.start_s;
      double from = s.start_s;  // when the segment's departures may happen
      if (split == FlowSplit::kGreenShare && s.lane_cycle >= 0) {
        const LaneCycle& c = (*cycles)[s.lane_cycle];
        if (c.green_s > 0) from = s.start_s + c.red_s;
      }
      const double departing =
          std::max(0.0, std::min(hi, s.end_s) - std::max(lo, from));
      const double share = departing / (s.end_s - from);
      const double a = CountAt(counts, s.start_s) - CountAt(counts, s.end_s);
      const double mT = MaxCount(counts, s.start_s, s.end_s) * len;
      parts.push_back({i, share, a, mT, overlap, departing});
      sum_a += share * a;
      sum_m += share * mT;
      sum_departing += departing;
      sum_overlap += overlap;
    }
    IntervalSplit split;
    split.lane = lane;
    split.interval_start_s = lo;
    split.flow_veh = fi.flow_veh;
    bool fallback = !(sum_m > 0.0);
    double zeta = fallback ? 0.0 : (fi.flow_veh - sum_a) / sum_m;
    if (!fallback && zeta < 0) fallback = true;
    if (!fallback)
      for (const Part& p : parts)
        if (p.share * (p.a + zeta * p.mT) < 0) fallback = true;
    std::vector<double> amount(parts.size());
    double assigned = 0.0;
    for (size_t j = 0; j < parts.size(); ++j) {
      const Part& p = parts[j];
      // The fallback shares the flow by departure time, or by time where
      // the interval holds no green (a flow counted on red).
      amount[j] = !fallback ? p.share * (p.a + zeta * p.mT)
                  : sum_departing > 0.0
                      ? fi.flow_veh * p.departing / sum_departing
                      : fi.flow_veh * p.overlap / sum_overlap;
      assigned += amount[j];
    }
    // Put the rounding residue on the largest part so that the parts add up
    // to the interval flow to the last bit it can.
    if (!parts.empty()) {
      size_t big =
          std::max_element(amount.begin(), amount.end()) - amount.begin();
      amount[big] += fi.flow_veh - assigned;
    }
    for (size_t j = 0; j < parts.size(); ++j) {
      const Segment& s = segs[parts[j].seg];
      if (s.lane_cycle >= 0) {
        LaneCycle& c = (*cycles)[s.lane_cycle];
        c.cycle_flow_veh += amount[j];
        covered[s.lane_cycle] += parts[j].overlap;
        c.flow_split_fallback |= fallback;
        split.to_cycles_veh += amount[j];
      } else {
        split.to_uncovered_veh += amount[j];
      }
    }
    split.zeta = zeta;
    split.fallback = fallback;
    summary->fallback_intervals += fallback;
    summary->splits.push_back(split);
  }
  for (int id : lane_cycle_ids) {
    LaneCycle& c = (*cycles)[id];
    c.flow_complete = std::abs(covered[id] - c.cycle_s()) < 1e-6;
    summary->incomplete_flow += !c.flow_complete;
  }
}

// One green of a lane: a phase's green, or the greens of consecutive
// phases with no clearance between them, merged.
struct LaneGreen {
  double start_s = 0.0, end_s = 0.0;
  int first_cycle = 0, last_cycle = 0;  // the cycles it starts and ends in
};

// Cycles first..last run back to back (within the tolerance).
bool Contiguous(const std::vector<CycleTiming>& cycles, int first, int last,
                double tolerance_s) {
  for (int k = first; k < last; ++k)
    if (std::abs(cycles[k + 1].start_s - cycles[k].end_s()) > tolerance_s)
      return false;
  return true;
}

// The lane's greens in time order. A lane green in two phases with a
// clearance between them has two greens, so two lane-cycles per cycle.
std::vector<LaneGreen> LaneGreens(const Intersection& x,
                                  const std::vector<CycleTiming>& cycles,
                                  int lane, double tolerance_s) {
  std::vector<LaneGreen> greens;
  for (size_t k = 0; k < cycles.size(); ++k) {
    const CycleTiming& c = cycles[k];
    for (int p : x.GreenPositions(c.phase_order, lane)) {
      // A skipped phase: the lane's red runs on to its next green.
      if (c.Skipped(p)) continue;
      const double start = c.GreenStart(p), end = start + c.green_s[p];
      const int ki = static_cast<int>(k);
      if (!greens.empty() && start - greens.back().end_s <= tolerance_s &&
          Contiguous(cycles, greens.back().last_cycle, ki, tolerance_s)) {
        greens.back().end_s = end;
        greens.back().last_cycle = ki;
      } else {
        greens.push_back({start, end, ki, ki});
      }
    }
  }
  return greens;
}

}  // namespace

std::vector<LaneCycle> BuildLaneCycles(const Intersection& x,
                                       const DetectorLog& log,
                                       double timing_tolerance_s,
                                       LaneCycleSummary* summary,
                                       FlowSplit split) {
  std::vector<LaneCycle> out;
  const double gap_limit = 1.5 * x.count_interval_s;
  for (size_t l = 0; l < x.lanes.size(); ++l) {
    if (!x.lanes[l].signalized) continue;
    std::vector<int> ids;
    const CountSeries& counts = log.counts[l];
    const std::vector<LaneGreen> greens =
        LaneGreens(x, log.cycles, static_cast<int>(l), timing_tolerance_s);
    for (size_t i = 1; i < greens.size(); ++i) {
      const LaneGreen& a = greens[i - 1];
      const LaneGreen& b = greens[i];
      if (!Contiguous(log.cycles, a.last_cycle, b.first_cycle,
                      timing_tolerance_s)) {
        ++summary->timing_breaks;
        continue;
      }
      LaneCycle c;
      c.lane = static_cast<int>(l);
      c.cycle_index = b.first_cycle;
      c.phase_order = log.cycles[b.first_cycle].phase_order;
      c.start_s = a.end_s;
      c.prev_green_s = a.end_s - a.start_s;
      c.red_s = b.start_s - a.end_s;
      c.green_s = b.end_s - b.start_s;
      auto lo = std::lower_bound(counts.time_s.begin(), counts.time_s.end(),
                                 c.start_s);
      auto hi = std::lower_bound(counts.time_s.begin(), counts.time_s.end(),
                                 c.end_s());
      double prev = c.start_s;
      for (auto it = lo; it != hi; ++it) {
        c.t_s.push_back(*it - c.start_s);
        c.count_veh.push_back(counts.count_veh[it - counts.time_s.begin()]);
        if (*it - prev > gap_limit) c.count_gap = true;
        prev = *it;
      }
      if (c.end_s() - prev > gap_limit) c.count_gap = true;
      const double mid = c.start_s + 0.5 * c.cycle_s();
      c.interval_start_s =
          std::floor(mid / x.flow_interval_s) * x.flow_interval_s;
      for (const FlowInterval& fi : log.flows[l])
        if (fi.start_s <= mid && mid < fi.start_s + x.flow_interval_s) {
          c.interval_start_s = fi.start_s;
          c.interval_recorded = true;
        }
      ids.push_back(static_cast<int>(out.size()));
      out.push_back(std::move(c));
    }
    SplitLaneFlows(static_cast<int>(l), x, log, &out, ids, split, summary);
  }
  summary->lane_cycles = static_cast<int>(out.size());
  return out;
}

}  // namespace d2tsc
