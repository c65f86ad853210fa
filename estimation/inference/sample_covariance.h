// The mean and covariance of a set of points in three coordinates: the
// copula sampler's pools (the random walk's shape, the copula's
// correlations), refitted every round of every lane-cycle.
#ifndef D2TSC_ESTIMATION_INFERENCE_SAMPLE_COVARIANCE_H_
#define D2TSC_ESTIMATION_INFERENCE_SAMPLE_COVARIANCE_H_

#include <Eigen/Core>

namespace d2tsc {

// Mean and covariance (divisor n - 1) of points x[0, n), n >= 2; each point
// indexable by its coordinate, p[0 .. 2]. Four partial sums per entry, in
// two passes: one running sum per entry waits on each add's latency, and
// the pools hold thousands of points.
template <typename Point>
void SampleCovariance(const Point* x, int n, Eigen::Vector3d* mean,
                      Eigen::Matrix3d* cov) {
  double s[4][3] = {};
  int i = 0;
  for (; i + 4 <= n; i += 4)
    for (int q = 0; q < 4; ++q)
      for (int d = 0; d < 3; ++d) s[q][d] += x[i + q][d];
  for (; i < n; ++i)
    for (int d = 0; d < 3; ++d) s[0][d] += x[i][d];
  double m[3];
  for (int d = 0; d < 3; ++d)
    m[d] = ((s[0][d] + s[1][d]) + (s[2][d] + s[3][d])) / n;
  // The six distinct entries: 00, 01, 02, 11, 12, 22.
  double c[4][6] = {};
  auto add = [&](double* to, const Point& p) {
    const double e0 = p[0] - m[0], e1 = p[1] - m[1], e2 = p[2] - m[2];
    to[0] += e0 * e0;
    to[1] += e0 * e1;
    to[2] += e0 * e2;
    to[3] += e1 * e1;
    to[4] += e1 * e2;
    to[5] += e2 * e2;
  };
  i = 0;
  for (; i + 4 <= n; i += 4)
    for (int q = 0; q < 4; ++q) add(c[q], x[i + q]);
  for (; i < n; ++i) add(c[0], x[i]);
  double e[6];
  for (int k = 0; k < 6; ++k)
    e[k] = ((c[0][k] + c[1][k]) + (c[2][k] + c[3][k])) / (n - 1);
  *mean = Eigen::Vector3d(m[0], m[1], m[2]);
  // Entry by entry, not by Eigen's comma initialiser: GCC 12 with LTO
  // compiled that, inlined into CopulaProposal::Fit, to a covariance whose
  // entries after the first were 0 (no copula was ever fitted).
  constexpr int kEntry[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) (*cov)(a, b) = e[kEntry[a][b]];
}

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_SAMPLE_COVARIANCE_H_
