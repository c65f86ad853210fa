// Options of the copula proposal (copula_proposal.h), on their own so that
// SamplerOptions can hold them without the proposal's dependencies.
#ifndef D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_OPTIONS_H_
#define D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_OPTIONS_H_

namespace d2tsc {

struct CopulaProposalOptions {
  // Scale of the normal scores' covariance: > 1 widens the proposal so
  // that it covers the target's tails.
  double inflation = 1.1;
  // Factor on the slope of the outer segments beyond the outer knots.
  double tail_slope_factor = 1.5;
  // Outermost knot, in standard normal scores (the knots run evenly over
  // [-outer_score, outer_score]).
  double outer_score = 2.0;
  // Knots per coordinate (3 to kMaxKnots).
  int knots = 9;
  // A defensive component: this share of the proposal has its scores
  // widened by wide_factor more, which bounds the importance weights of
  // states in the tails (a chain would otherwise stick there).
  double wide_share = 0.25;
  double wide_factor = 2.0;
  void Validate() const;  // throws OptionError naming the field
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_OPTIONS_H_
