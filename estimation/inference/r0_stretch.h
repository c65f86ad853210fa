// R0Stretch: the coordinates in which the chains move: along the Newell
// model's r_0 (theta[2]), stretched, and optionally v_n sheared by r_0.
// The prior of a cycle after a cleared queue has a half-normal spike at
// r_0 = 0 a few hundredths of a vehicle wide beside a carried mode vehicles
// wide, and chains in r_0 itself need more than the default budget to cross
// between them (NewellSbcTest at a 0.05 veh spike). In y the stretch widens
// [0, knee) by 1 / slope:
//   r_0 = slope y                     for y <  knee / slope,
//   r_0 = knee + (y - knee / slope)   above,
// so the spike is as wide to the proposals as a spike 1 / slope times
// wider, and the carried mode keeps its width. The map is piecewise linear,
// so its log-Jacobian is log(slope) below the knee and 0 above: the density
// in y is the posterior's, exactly, and draws mapped back are its draws.
//
// A shear k >= 0 also moves the first coordinate: y_0 = v_n + k r_0. With
// k = 1 / T_c on a cycle that clears, y_0 is the rate of its departures,
// which the split flow pins: a carried queue r_0 then trades against v_n
// along y_2 alone. The shear's Jacobian is 1. The box in y is the theta
// box's image's bounding box; a y whose v_n leaves the theta box has
// density 0 there (StretchedDensity).
#ifndef D2TSC_ESTIMATION_INFERENCE_R0_STRETCH_H_
#define D2TSC_ESTIMATION_INFERENCE_R0_STRETCH_H_

#include <cmath>
#include <vector>

#include "estimation/inference/mh_sampler.h"

namespace d2tsc {

class R0Stretch {
 public:
  // slope in (0, 1] (1: y is r_0), knee > 0, veh. With a shear k >= 0
  // (v_n per vehicle of r_0) the first coordinate is y_0 = v_n + k r_0.
  R0Stretch(double slope, double knee_veh, double shear = 0.0);
  bool identity() const { return slope_ == 1.0 && shear_ == 0.0; }
  double shear() const { return shear_; }

  double ToR0(double y) const {
    return y < y_knee_ ? slope_ * y : knee_ + (y - y_knee_);
  }
  double FromR0(double r0) const {
    return r0 < knee_ ? r0 / slope_ : y_knee_ + (r0 - knee_);
  }
  // log |d r_0 / d y| at y.
  double LogJacobian(double y) const { return y < y_knee_ ? log_slope_ : 0.0; }

  // The box, the Laplace approximation and points in y; draws back in
  // theta (the Laplace covariance by the map's Jacobian at its mean).
  Box ToChains(const Box& theta_box) const;
  LaplaceProposal ToChains(const LaplaceProposal& theta) const;
  Point3 FromTheta(const Point3& theta) const {
    return Point3(shear_ == 0.0 ? theta[0] : theta[0] + shear_ * theta[2],
                  theta[1], FromR0(theta[2]));
  }
  Point3 ToTheta(const Point3& y) const {
    const double r0 = ToR0(y[2]);
    return Point3(shear_ == 0.0 ? y[0] : y[0] - shear_ * r0, y[1], r0);
  }
  // Every chain's draws and accepted states mapped from y to theta.
  std::vector<ChainOutput> ToTheta(const std::vector<ChainOutput>& y) const;

 private:
  double slope_, knee_, y_knee_, log_slope_, shear_;
};

// A density over theta seen in the chains' coordinate y. Holds scratch
// space for its batches: one instance per thread.
class StretchedDensity : public LogDensity {
 public:
  // `theta_density` must outlive this.
  // With a shear, points whose v_n leaves [v_n_min, v_n_max] (the theta
  // box's) have density 0.
  StretchedDensity(const LogDensity& theta_density, const R0Stretch& stretch,
                   double v_n_min = 0.0, double v_n_max = INFINITY)
      : theta_(theta_density),
        stretch_(stretch),
        v_n_min_(v_n_min),
        v_n_max_(v_n_max) {}
  double operator()(const Point3& y) const override;
  void EvaluateBatch(const double* y0, const double* y1, const double* y2,
                     int count, double* out) const override;

 private:
  const LogDensity& theta_;
  R0Stretch stretch_;
  double v_n_min_, v_n_max_;
  mutable std::vector<double> v_n_, r0_;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_R0_STRETCH_H_
