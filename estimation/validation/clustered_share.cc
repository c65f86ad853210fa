#include "estimation/validation/clustered_share.h"

#include <cmath>

namespace d2tsc {

void ClusteredShare::Add(long cluster, bool hit) {
  Tally& t = by_cluster_[cluster];
  ++t.rows;
  t.hits += hit;
  ++rows_;
  hits_ += hit;
}

double ClusteredShare::share() const {
  return rows_ > 0 ? static_cast<double>(hits_) / rows_ : NAN;
}

double ClusteredShare::standard_error() const {
  const int k = clusters();
  if (k < 2) return NAN;
  const double p = share();
  double sum = 0.0;
  for (const auto& [cluster, t] : by_cluster_) {
    const double r = t.hits - p * t.rows;
    sum += r * r;
  }
  const double n = rows_;
  return std::sqrt(k / (k - 1.0) * sum / (n * n));
}

}  // namespace d2tsc
