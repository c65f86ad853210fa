#include "estimation/inference/r0_stretch.h"

#include <Eigen/Core>

#include "estimation/io/input_error.h"

namespace d2tsc {

R0Stretch::R0Stretch(double slope, double knee_veh, double shear)
    : slope_(slope), knee_(knee_veh), shear_(shear) {
  if (!(shear >= 0.0)) throw OptionError("r0_shear", "must be non-negative");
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
  if (shear_ == 0.0) return b;
  b.lower[0] += shear_ * theta_box.lower[2];
  b.upper[0] += shear_ * theta_box.upper[2];
  return b;
}

LaplaceProposal R0Stretch::ToChains(const LaplaceProposal& theta) const {
  LaplaceProposal y = theta;
  y.mean[2] = FromR0(theta.mean[2]);
  // dy / dr_0 at the mean: 1 / slope below the knee, 1 above.
  const double s = theta.mean[2] < knee_ ? 1.0 / slope_ : 1.0;
  y.covariance.row(2) *= s;
  y.covariance.col(2) *= s;
  if (shear_ == 0.0) return y;
  // y_0 = v_n + k r_0 = v_n + (k / s) y_2 near the mean.
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  a(0, 2) = shear_ / s;
  y.mean[0] = theta.mean[0] + shear_ * theta.mean[2];
  y.covariance = a * y.covariance * a.transpose();
  return y;
}

std::vector<ChainOutput> R0Stretch::ToTheta(
    const std::vector<ChainOutput>& y) const {
  std::vector<ChainOutput> theta = y;
  for (ChainOutput& c : theta) {
    for (Point3& x : c.draws) x = ToTheta(x);
    for (Point3& x : c.accepted_states) x = ToTheta(x);
  }
  return theta;
}

double StretchedDensity::operator()(const Point3& y) const {
  const Point3 theta = stretch_.ToTheta(y);
  if (!(theta[0] >= v_n_min_ && theta[0] <= v_n_max_)) return -INFINITY;
  return theta_(theta) + stretch_.LogJacobian(y[2]);
}

void StretchedDensity::EvaluateBatch(const double* y0, const double* y1,
                                     const double* y2, int count,
                                     double* out) const {
  r0_.resize(count);
  for (int i = 0; i < count; ++i) r0_[i] = stretch_.ToR0(y2[i]);
  const double k = stretch_.shear();
  if (k == 0.0) {
    theta_.EvaluateBatch(y0, y1, r0_.data(), count, out);
    for (int i = 0; i < count; ++i) out[i] += stretch_.LogJacobian(y2[i]);
    return;
  }
  // Points outside the theta box's v_n go to v_n_min (their result is
  // replaced below).
  v_n_.resize(count);
  for (int i = 0; i < count; ++i) {
    const double v = y0[i] - k * r0_[i];
    v_n_[i] = v >= v_n_min_ && v <= v_n_max_ ? v : v_n_min_;
  }
  theta_.EvaluateBatch(v_n_.data(), y1, r0_.data(), count, out);
  for (int i = 0; i < count; ++i) {
    const double v = y0[i] - k * r0_[i];
    out[i] = v >= v_n_min_ && v <= v_n_max_
                 ? out[i] + stretch_.LogJacobian(y2[i])
                 : -INFINITY;
  }
}

}  // namespace d2tsc
