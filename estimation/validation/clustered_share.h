// ClusteredShare: a share of rows (truths inside their intervals) with the
// standard error of its estimate when rows come in correlated clusters. A
// lane's cycles on one day share its fundamental diagram and its bias, so
// their misses come together, and a binomial error over the rows would
// claim a precision the data do not have. The error here is the
// cluster-robust (sandwich) one of a ratio estimator: with cluster c
// holding n_c rows of which y_c hit, p = sum y_c / N and
//
//   se^2 = k / (k - 1) x sum_c (y_c - p n_c)^2 / N^2
//
// over k clusters; with every row its own cluster it is the binomial
// sqrt(p (1 - p) / (N - 1)). An auditor reads a coverage of 0.846 +- 0.012
// against a band from 0.85 as a miss the data cannot tell from chance.
#ifndef D2TSC_ESTIMATION_VALIDATION_CLUSTERED_SHARE_H_
#define D2TSC_ESTIMATION_VALIDATION_CLUSTERED_SHARE_H_

#include <map>

namespace d2tsc {

class ClusteredShare {
 public:
  // One row of cluster `cluster`, a hit or not.
  void Add(long cluster, bool hit);
  int rows() const { return rows_; }
  int clusters() const { return static_cast<int>(by_cluster_.size()); }
  // NaN without rows.
  double share() const;
  // NaN with fewer than two clusters.
  double standard_error() const;

 private:
  struct Tally {
    int rows = 0, hits = 0;
  };
  std::map<long, Tally> by_cluster_;
  int rows_ = 0, hits_ = 0;
};

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_VALIDATION_CLUSTERED_SHARE_H_
