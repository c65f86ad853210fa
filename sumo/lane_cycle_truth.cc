#include "sumo/lane_cycle_truth.h"

#include <algorithm>

#include "estimation/io/estimate_writer.h"

namespace d2tsc {

void LaneCycleTruth::AddSecond(const LaneSecond& s, int pending, bool in_green,
                               double lane_length_m, double max_gap_m) {
  max_queue_m = std::max(max_queue_m, s.queue.length_m);
  max_farthest_halted_m =
      std::max(max_farthest_halted_m, s.queue.farthest_halted_m);
  if (s.queue.length_m >= lane_length_m - max_gap_m) at_lane_end = true;
  if (s.queue.length_m == 0.0 && in_green) cleared = true;
  delay_veh_s += s.delay_veh_s;
  max_pending = std::max(max_pending, pending);
}

void LaneCycleTruth::AddServed(const ObservedVehicle& v) {
  ++served;
  served_time_loss_s += v.time_loss_s;
}

void WriteLaneCycleTruthHeader(std::ostream& out, const std::string& prov,
                               const QueueTruthOptions& o) {
  out << prov
      << "# ground truth per lane-cycle (start of the lane's red to the "
         "start of its next red)\n"
      << "# max_queue_m: largest queue length on the lane, sampled each "
         "second. The queue is a chain from the stop line of vehicles in "
         "the queue state (entered below "
      << o.halt_speed_m_s << " m/s, left above " << o.release_speed_m_s
      << " m/s), each within " << o.max_gap_m
      << " m (net gap) of the member ahead or of the stop line; a member "
         "stays one while it keeps the queue state, so a discharging queue "
         "keeps its standing tail. Length = stop line to the rear of the "
         "farthest member. A vehicle stopped away from the chain is not "
         "queued; vehicles that have not moved since their insertion and "
         "vehicles at a scheduled stop neither join nor break the chain\n"
      << "# max_halted_m: the old, literal definition, for comparison: the "
         "largest distance from the stop line to the rear of any vehicle "
         "below "
      << o.halt_speed_m_s << " m/s on the lane, chained or not\n"
      << "# start_queue_m: the queue at the lane-cycle's first second (the "
         "residual queue carried from the previous cycle)\n"
      << "# start_vehicles: vehicles on the lane at that second\n"
      << "# delay_veh_s: sum over vehicles on the lane of (1 - v / v_free) "
         "dt, v_free = lane speed limit x the vehicle's speed factor "
         "(SUMO's timeLoss), over the lane-cycle's seconds\n"
      << "# served_veh: vehicles that crossed the stop line during the "
         "lane-cycle\n"
      << "# control_delay_s_veh: the mean time loss of the served vehicles "
         "over their whole time on the incoming lanes (HCM's control delay "
         "per vehicle, s/veh), 0 when none was served\n"
      << "# cleared: 1 if at some second of the green the lane had no "
         "queue; 0 = the queue outlasted the green (oversaturated)\n"
      << "# at_lane_end: 1 if the queue reached within " << o.max_gap_m
      << " m of the lane's upstream end (the network's edge): the truth is "
         "censored, max_queue_m a lower bound\n"
      << "# pending_veh: the most vehicles SUMO held back for insertion on "
         "the lane's approach edge (all its lanes) at one second of the "
         "lane-cycle: queued outside the network, in neither max_queue_m "
         "nor the delays\n"
      << "lane,cycle_start_s,red_s,green_s,max_queue_m,delay_veh_s,served_veh,"
         "cleared,start_queue_m,at_lane_end,start_vehicles,max_halted_m,"
         "control_delay_s_veh,pending_veh\n";
}

void WriteLaneCycleTruthRow(std::ostream& out, const std::string& lane,
                            double red_s, double green_s,
                            const LaneCycleTruth& t) {
  out << lane << ',' << FormatNumber(t.start_s) << ',' << FormatNumber(red_s)
      << ',' << FormatNumber(green_s) << ',' << FormatNumber(t.max_queue_m)
      << ',' << FormatNumber(t.delay_veh_s) << ',' << t.served << ','
      << (t.cleared ? 1 : 0) << ',' << FormatNumber(t.start_queue_m) << ','
      << (t.at_lane_end ? 1 : 0) << ',' << t.start_vehicles << ','
      << FormatNumber(t.max_farthest_halted_m) << ','
      << FormatNumber(t.served ? t.served_time_loss_s / t.served : 0.0) << ','
      << t.max_pending << '\n';
}

}  // namespace d2tsc
