#include "estimation/inference/newell_quantities.h"

#include <algorithm>
#include <cmath>

namespace d2tsc {

NewellQuantities::NewellQuantities(const NewellLane& lane,
                                   const NewellCycle& cycle,
                                   const LaneCycle* counts,
                                   const GpFactor* factor)
    : lane_(lane), cycle_(cycle), factor_(counts ? factor : nullptr) {
  NewellQuantityConstants& k = batch_;
  k.curves = CurveGeometryOf(lane, cycle);
  k.jam_density_veh_m = lane.jam_density_veh_m;
  k.free_speed_m_s = lane.free_speed_m_s;
  k.wave_speed_m_s = lane.wave_speed_m_s();
  k.halt_time_s = lane.halt_time_s;
  k.storage_m = lane.storage_m;
  if (factor_ == nullptr) return;
  const int n = static_cast<int>(counts->t_s.size());
  t_ = Eigen::Map<const Eigen::VectorXd>(counts->t_s.data(), n);
  y_ = Eigen::Map<const Eigen::VectorXd>(counts->count_veh.data(), n);
  r_.resize(n);
  g_.resize(factor_->padded_size());
  term_.resize(n);
  dt_.resize(n);
  for (int i = 0; i < n; ++i)
    dt_[i] = (i + 1 < n ? t_[i + 1] : cycle_.cycle_s()) - t_[i];
  t_f32_.assign(t_.data(), t_.data() + n);
  y_f32_.assign(y_.data(), y_.data() + n);
  dt_f32_.assign(dt_.data(), dt_.data() + n);
  k.n = n;
  k.t = t_f32_.data();
  k.y = y_f32_.data();
  k.dt = dt_f32_.data();
  k.smoother = factor_->smoother_f32().data();
  k.stride = factor_->padded_size();
}

void NewellQuantities::Batch(const Point3* x, int count,
                             DrawQuantities* out) const {
  if (batch_.n > kNewellQuantitiesMaxSamples) {
    for (int i = 0; i < count; ++i) out[i] = (*this)(x[i]);
    return;
  }
  // Scratch per thread, grown to the largest batch: no allocation per call.
  thread_local std::vector<double> scratch;
  scratch.resize(8 * static_cast<size_t>(count));
  double* in[3] = {scratch.data(), scratch.data() + count,
                   scratch.data() + 2 * count};
  double* q[5];
  for (int j = 0; j < 5; ++j) q[j] = scratch.data() + (3 + j) * count;
  for (int i = 0; i < count; ++i)
    for (int d = 0; d < 3; ++d) in[d][i] = x[i][d];
  NewellQuantitiesBatch(batch_, in[0], in[1], in[2], count, q[0], q[1], q[2],
                        q[3], q[4]);
  for (int i = 0; i < count; ++i)
    out[i] = {q[0][i], q[1][i], q[2][i], q[3][i], q[4][i] != 0.0};
}

DrawQuantities NewellQuantities::operator()(const Point3& x) const {
  const NewellModel m(lane_, cycle_, {x[0], x[1], x[2]});
  const NewellQueueDelay qd = m.QueueDelay();
  DrawQuantities out{qd.max_queue_m, qd.delay_veh_s, qd.end_residual_veh,
                     qd.departures_veh, qd.oversaturated};
  if (factor_ == nullptr) return out;
  const int n = static_cast<int>(t_.size());
  const double* t = t_.data();
  double* r = r_.data();
  for (int i = 0; i < n; ++i) r[i] = y_[i] - m.Count(t[i]);
  // The samples are in time order: those before the queue clears are a
  // prefix, and their smooth residuals S r one product with the smoother's
  // top rows.
  const double lead = m.lead_s();
  int k = 0;
  while (k < n && t[k] + lead < qd.clear_s) ++k;
  factor_->SmoothPrefix(r, k, g_.data());
  // Delay: each sample stands for the stretch dt up to the next one. The
  // terms are branch-free (so the loop vectorises) and summed in order.
  const double* g = g_.data();
  double* term = term_.data();
  for (int i = 0; i < k; ++i) {
    const double s = t[i] + lead;
    const double v = m.Arrivals(s) - m.Departures(s);
    const double e = dt_[i] * (std::max(0.0, v + g[i]) - v);
    term[i] = m.FreeAt(t[i]) ? e : 0.0;
  }
  double extra = 0.0;
  for (int i = 0; i < k; ++i) extra += term[i];
  out.delay_veh_s = std::max(0.0, qd.delay_veh_s + extra);
  return out;
}

}  // namespace d2tsc
