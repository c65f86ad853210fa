// CopulaProposalBatch: CopulaProposal's draws many at once, one per SIMD
// lane, from random numbers drawn beforehand (the sampler draws a block's
// numbers ahead, then maps them together). The quantile maps' knots are
// gathered per lane, their exponential tails and the score density's
// mixture use Highway's vector exp and log1p. Dispatched at run time like
// gp_kernels.h; every lane does the same fused arithmetic, so AVX2 and
// AVX-512 give the same bits. Against CopulaProposal::Draw the values agree
// to rounding (copula_proposal_test.cc).
#ifndef D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_BATCH_H_
#define D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_BATCH_H_

namespace d2tsc {

// What the batch needs of a fitted CopulaProposal (its internals, flat).
struct CopulaBatchView {
  struct Marginal {
    const double* x = nullptr;          // the knots' values
    const double* log_slope = nullptr;  // log dz/dx per segment
    double lower = 0, upper = 1;
    double log_gap_low = 0, log_gap_high = 0;
    // The tails' rates as reciprocals: a product per lane, not a division.
    double inv_rate_low = 1, inv_rate_high = 1;
    double log_rate_low = 0, log_rate_high = 0;
    double margin = 0;  // Inside()'s distance from the bounds
  };
  Marginal marginal[3];
  double z0 = -2.5, dz = 0.25, inv_dz = 4;
  int knots = 21;
  // The main and the wide component: lower Cholesky factors and their
  // inverses (row-major 3x3), log normalisers.
  double chol[2][9] = {}, chol_inv[2][9] = {}, log_norm[2] = {};
  double wide_share = 0;
};

// For i < count: the draw whose component uniform is pick[i] and whose
// standard normals are n0..n2[i], into x0..x2[i], and its log q into
// log_q[i]; NaN there where the draw had to be moved inside the box (a
// tail's exp underflowed), whose density the caller computes from x.
void CopulaDrawBatch(const CopulaBatchView& q, const double* pick,
                     const double* n0, const double* n1, const double* n2,
                     int count, double* x0, double* x1, double* x2,
                     double* log_q);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_COPULA_PROPOSAL_BATCH_H_
