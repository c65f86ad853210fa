#include "sumo/incoming_lanes.h"

#include <libsumo/libsumo.h>

#include <algorithm>

#include "estimation/io/estimate_writer.h"

namespace d2tsc {

RecordingFiles::RecordingFiles(const std::string& out_dir)
    : counts(out_dir + "/counts.csv"),
      flows(out_dir + "/flows.csv"),
      timing(out_dir + "/timing.csv"),
      truth(out_dir + "/truth_lane_cycles.csv"),
      truth_intervals(out_dir + "/truth_intervals.csv") {}

void RecordingFiles::Commit() {
  for (OutputFile* f : {&counts, &flows, &timing, &truth, &truth_intervals})
    f->Commit();
}

IncomingLanes::IncomingLanes(const Intersection& x,
                             const std::vector<SumoLane>& lanes,
                             const std::vector<double>& detection_range_m,
                             const QueueTruthOptions& truth)
    : x_(x), truth_(truth) {
  const int L = static_cast<int>(x.lanes.size());
  for (int l = 0; l < L; ++l) {
    observers_.emplace_back(l, lanes[l].sumo_lane, detection_range_m[l]);
    approach_edge_.push_back(libsumo::Lane::getEdgeID(lanes[l].sumo_lane));
  }
  open_.resize(L);
  now_.resize(L);
  flow_.assign(L, 0.0);
  count_sum_.assign(L, 0.0);
  count_max_.assign(L, 0.0);
  queue_.assign(L, 0.0);
}

void IncomingLanes::Observe(double now, bool sample,
                            const std::vector<bool>& in_green,
                            std::ostream& counts) {
  const int L = static_cast<int>(observers_.size());
  ++step_;
  pending_.Update();
  for (int l = 0; l < L; ++l) {
    now_[l] = observers_[l].Observe(truth_, &vehicles_, step_);
    const LaneSecond& s = now_[l];
    if (sample) {
      counts << FormatNumber(now) << ',' << x_.lanes[l].id << ','
             << s.count_in_range << '\n';
      count_sum_[l] += s.count_in_range;
      count_max_[l] = std::max(count_max_[l], s.count_in_range);
    }
    if (x_.lanes[l].signalized) {
      open_[l].AddSecond(s, pending_.OnEdge(approach_edge_[l]), in_green[l],
                         observers_[l].length_m(), truth_.max_gap_m);
      delay_ += s.delay_veh_s;
      total_delay_veh_s_ += s.delay_veh_s;
      queue_[l] = std::max(queue_[l], s.queue.length_m);
    }
  }
  samples_ += sample;
  // Vehicles gone from the incoming lanes crossed a stop line (of the lane
  // they were last seen on). No per-vehicle map is rebuilt each second.
  for (auto it = vehicles_.begin(); it != vehicles_.end();) {
    if (it->second.seen_step == step_) {
      ++it;
      continue;
    }
    const int l = it->second.lane;
    flow_[l] += 1;
    ++crossed_;
    if (x_.lanes[l].signalized) {
      open_[l].AddServed(it->second);
      served_ += 1;
    }
    it = vehicles_.erase(it);
  }
}

bool IncomingLanes::StartLaneCycle(int l, double start_s, double red_s,
                                   std::ostream& truth) {
  LaneCycleTruth& c = open_[l];
  const bool written = c.start_s >= 0;
  if (written)
    WriteLaneCycleTruthRow(truth, x_.lanes[l].id, red_s,
                           start_s - c.start_s - red_s, c);
  c = LaneCycleTruth{};
  c.start_s = start_s;
  c.start_queue_m = now_[l].queue.length_m;  // the last second's
  c.start_vehicles = now_[l].vehicles;
  return written;
}

IncomingInterval IncomingLanes::EndInterval(double start_s, bool write,
                                            std::ostream& flows,
                                            std::ostream& truth_int) {
  const int L = static_cast<int>(observers_.size());
  IncomingInterval out;
  out.flow_veh = flow_;
  out.max_count_veh = count_max_;
  for (int l = 0; l < L; ++l) {
    out.mean_count_veh.push_back(samples_ ? count_sum_[l] / samples_ : 0.0);
    out.sum_max_queue_m += queue_[l];
  }
  if (write) {
    for (int l = 0; l < L; ++l)
      flows << FormatNumber(start_s) << ',' << x_.lanes[l].id << ',' << flow_[l]
            << '\n';
    truth_int << FormatNumber(start_s) << ',' << FormatNumber(delay_) << ','
              << served_ << ',' << FormatNumber(out.sum_max_queue_m) << '\n';
  }
  std::fill(flow_.begin(), flow_.end(), 0.0);
  std::fill(count_sum_.begin(), count_sum_.end(), 0.0);
  std::fill(count_max_.begin(), count_max_.end(), 0.0);
  std::fill(queue_.begin(), queue_.end(), 0.0);
  samples_ = 0;
  delay_ = served_ = 0.0;
  return out;
}

}  // namespace d2tsc
