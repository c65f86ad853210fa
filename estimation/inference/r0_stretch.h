// R0Stretch: the coordinate in which the chains move along the Newell
// model's r_0 (theta[2]). The prior of a cycle after a cleared queue has a
// half-normal spike at r_0 = 0 a few hundredths of a vehicle wide beside a
// carried mode vehicles wide, and chains in r_0 itself need more than the
// default budget to cross between them (NewellSbcTest at a 0.05 veh spike).
// In y the stretch widens [0, knee) by 1 / slope:
//   r_0 = slope y                     for y <  knee / slope,
//   r_0 = knee + (y - knee / slope)   above,
// so the spike is as wide to the proposals as a spike 1 / slope times
// wider, and the carried mode keeps its width. The map is piecewise linear,
// so its log-Jacobian is log(slope) below the knee and 0 above: the density
// in y is the posterior's, exactly, and draws mapped back are its draws.
#ifndef D2TSC_ESTIMATION_INFERENCE_R0_STRETCH_H_
#define D2TSC_ESTIMATION_INFERENCE_R0_STRETCH_H_

#include <cmath>
#include <vector>

#include "estimation/inference/mh_sampler.h"

namespace d2tsc {

class R0Stretch {
 public:
  // slope in (0, 1] (1: y is r_0), knee > 0, veh.
  R0Stretch(double slope, double knee_veh);
  bool identity() const { return slope_ == 1.0; }

  double ToR0(double y) const {
    return y < y_knee_ ? slope_ * y : knee_ + (y - y_knee_);
  }
  double FromR0(double r0) const {
    return r0 < knee_ ? r0 / slope_ : y_knee_ + (r0 - knee_);
  }
  // log |d r_0 / d y| at y.
  double LogJacobian(double y) const { return y < y_knee_ ? log_slope_ : 0.0; }

  // The box, the Laplace approximation and points in y; draws back in
  // theta (the Laplace covariance by the map's slope at its mean).
  Box ToChains(const Box& theta_box) const;
  LaplaceProposal ToChains(const LaplaceProposal& theta) const;
  Point3 ToTheta(const Point3& y) const {
    return Point3(y[0], y[1], ToR0(y[2]));
  }
  // Every chain's draws and accepted states mapped from y to theta.
  std::vector<ChainOutput> ToTheta(const std::vector<ChainOutput>& y) const;

 private:
  double slope_, knee_, y_knee_, log_slope_;
};

// A density over theta seen in the chains' coordinate y. Holds scratch
// space for its batches: one instance per thread.
class StretchedDensity : public LogDensity {
 public:
  // `theta_density` must outlive this.
  StretchedDensity(const LogDensity& theta_density, const R0Stretch& stretch)
      : theta_(theta_density), stretch_(stretch) {}
  double operator()(const Point3& y) const override;
  void EvaluateBatch(const double* y0, const double* y1, const double* y2,
                     int count, double* out) const override;

 private:
  const LogDensity& theta_;
  R0Stretch stretch_;
  mutable std::vector<double> r0_;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_R0_STRETCH_H_
