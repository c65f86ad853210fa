// RadixOrder: the indices of n doubles in increasing order of value, by a
// least-significant-digit radix sort on the values' bits. The summaries sort
// a few thousand values per quantity and lane-cycle; at that size Boost's
// spreadsort hands over to a comparison sort (below 3 000 elements), which
// was the largest cost of a summary. The passes run on the top four bytes
// of the keys, and an insertion pass orders the few keys that share them
// (the full eight passes where many do). The sort is stable: equal values
// keep their index order, so the result is a pure function of the values.
#ifndef D2TSC_ESTIMATION_INFERENCE_RADIX_ORDER_H_
#define D2TSC_ESTIMATION_INFERENCE_RADIX_ORDER_H_

#include <cstdint>
#include <vector>

namespace d2tsc {

// Scratch space of RadixOrder, reused across calls (one per thread).
struct RadixWorkspace {
  std::vector<std::uint64_t> keys, keys_tmp;
  std::vector<int> index_tmp;
};

// Writes to `order` (resized to n) the indices 0..n-1 of `values` sorted
// by value, ties in index order. -0.0 sorts before +0.0; the values must
// not be NaN.
void RadixOrder(const double* values, int n, std::vector<int>* order,
                RadixWorkspace* workspace);

// Sorts `values` in place (the same sort, without indices).
void RadixSort(std::vector<double>* values, RadixWorkspace* workspace);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_RADIX_ORDER_H_
