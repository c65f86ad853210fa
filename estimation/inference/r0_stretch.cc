#include "estimation/inference/r0_stretch.h"

#include "estimation/io/input_error.h"

namespace d2tsc {

R0Stretch::R0Stretch(double slope, double knee_veh)
    : slope_(slope), knee_(knee_veh) {
  if (!(slope > 0.0 && slope <= 1.0))
    throw OptionError("r0_stretch_slope", "must be in (0, 1]");
  if (!(knee_veh > 0.0))
    throw OptionError("r0_stretch_knee_veh", "must be positive");
  // Without a stretch the map is the identity to the bit.
  if (slope_ == 1.0) knee_ = INFINITY;
  y_knee_ = knee_ / slope_;
  log_slope_ = std::log(slope_);
}

Box R0Stretch::ToChains(const Box& theta_box) const {
  Box b = theta_box;
  b.lower[2] = FromR0(theta_box.lower[2]);
  b.upper[2] = FromR0(theta_box.upper[2]);
  return b;
}

LaplaceProposal R0Stretch::ToChains(const LaplaceProposal& theta) const {
  LaplaceProposal y = theta;
  y.mean[2] = FromR0(theta.mean[2]);
  // dy / dr_0 at the mean: 1 / slope below the knee, 1 above.
  const double s = theta.mean[2] < knee_ ? 1.0 / slope_ : 1.0;
  y.covariance.row(2) *= s;
  y.covariance.col(2) *= s;
  return y;
}

std::vector<ChainOutput> R0Stretch::ToTheta(
    const std::vector<ChainOutput>& y) const {
  std::vector<ChainOutput> theta = y;
  for (ChainOutput& c : theta) {
    for (Point3& x : c.draws) x[2] = ToR0(x[2]);
    for (Point3& x : c.accepted_states) x[2] = ToR0(x[2]);
  }
  return theta;
}

double StretchedDensity::operator()(const Point3& y) const {
  return theta_(stretch_.ToTheta(y)) + stretch_.LogJacobian(y[2]);
}

void StretchedDensity::EvaluateBatch(const double* y0, const double* y1,
                                     const double* y2, int count,
                                     double* out) const {
  r0_.resize(count);
  for (int i = 0; i < count; ++i) r0_[i] = stretch_.ToR0(y2[i]);
  theta_.EvaluateBatch(y0, y1, r0_.data(), count, out);
  for (int i = 0; i < count; ++i) out[i] += stretch_.LogJacobian(y2[i]);
}

}  // namespace d2tsc
