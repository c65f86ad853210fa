#include "rl/state_features.h"

namespace d2tsc {

std::vector<std::string> StateFeatureNames(const Intersection& x,
                                           const StateFeatureOptions& o) {
  std::vector<std::string> names;
  for (const Lane& lane : x.lanes)
    if (lane.signalized) names.push_back("flow_" + lane.id);
  for (const Lane& lane : x.lanes)
    if (lane.signalized) names.push_back("count_" + lane.id);
  for (const PhaseOrder& order : x.phase_orders)
    names.push_back("order_" + order.id);
  if (o.phase_pooling)
    for (int p = 0; p < x.phases_per_cycle(); ++p)
      names.push_back("ppl_" + std::to_string(p + 1));
  return names;
}

std::vector<double> StateFeatures(const Intersection& x, const CoarseState& s,
                                  const StateFeatureOptions& o) {
  std::vector<double> f;
  const int L = static_cast<int>(x.lanes.size());
  for (int l = 0; l < L; ++l)
    if (x.lanes[l].signalized) f.push_back(s.flow_veh[l]);
  for (int l = 0; l < L; ++l)
    if (x.lanes[l].signalized) f.push_back(s.mean_count_veh[l]);
  for (int k = 0; k < static_cast<int>(x.phase_orders.size()); ++k)
    f.push_back(k == s.phase_order ? 1.0 : 0.0);
  if (o.phase_pooling) {
    const std::vector<int>& phases = x.phase_orders[s.phase_order].phases;
    for (int phase : phases) {
      double sum = 0.0;
      for (int lane : x.phases[phase].lanes) sum += s.flow_veh[lane];
      f.push_back(sum);
    }
  }
  return f;
}

}  // namespace d2tsc
