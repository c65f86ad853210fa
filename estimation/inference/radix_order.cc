#include "estimation/inference/radix_order.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <numeric>
#include <utility>

namespace d2tsc {
namespace {

constexpr int kDigits = 8;  // bytes of a key, one pass each
constexpr int kBuckets = 256;
using Histograms = std::array<std::array<std::uint32_t, kBuckets>, kDigits>;

// An unsigned key in the order of the double: flip every bit of a negative
// value (so larger magnitudes come first) and the sign bit of the others.
inline std::uint64_t KeyOf(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  const std::uint64_t mask =
      (b >> 63) ? ~std::uint64_t{0} : std::uint64_t{1} << 63;
  return b ^ mask;
}
inline double ValueOf(std::uint64_t key) {
  const std::uint64_t b = (key >> 63) ? key ^ (std::uint64_t{1} << 63) : ~key;
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// The byte histograms of passes first_digit .. kDigits - 1 in one read of
// the keys.
void Count(const std::uint64_t* keys, int n, int first_digit, Histograms* h) {
  for (int d = first_digit; d < kDigits; ++d) (*h)[d].fill(0);
  for (int i = 0; i < n; ++i) {
    const std::uint64_t k = keys[i];
    for (int d = first_digit; d < kDigits; ++d)
      ++(*h)[d][(k >> (8 * d)) & 0xff];
  }
}

// Whether pass d moves anything: not when every key has the same byte.
bool PassNeeded(const std::array<std::uint32_t, kBuckets>& row, int n,
                std::uint64_t first_key, int d) {
  return row[(first_key >> (8 * d)) & 0xff] != static_cast<std::uint32_t>(n);
}

// Exclusive prefix sums: each bucket's first slot.
void Offsets(std::array<std::uint32_t, kBuckets>& row) {
  std::uint32_t sum = 0;
  for (std::uint32_t& c : row) {
    const std::uint32_t count = c;
    c = sum;
    sum += count;
  }
}

// The byte passes d = first_digit .. kDigits - 1 over keys[0, n), skipping
// those where every key has the same byte; move(i, slot) carries key i's
// payload to its slot and swap() swaps the payload's buffers after each
// pass. Returns the buffer that holds the sorted keys (`keys` or
// `scratch`).
template <typename Move, typename Swap>
std::uint64_t* SortKeys(std::uint64_t* keys, std::uint64_t* scratch, int n,
                        int first_digit, Move move, Swap swap) {
  Histograms h;
  Count(keys, n, first_digit, &h);
  for (int d = first_digit; d < kDigits; ++d) {
    if (!PassNeeded(h[d], n, keys[0], d)) continue;
    Offsets(h[d]);
    const int shift = 8 * d;
    for (int i = 0; i < n; ++i) {
      const std::uint32_t slot = h[d][(keys[i] >> shift) & 0xff]++;
      scratch[slot] = keys[i];
      move(i, slot);
    }
    std::swap(keys, scratch);
    swap();
  }
  return keys;
}

// The summaries' values are a lane-cycle's draws: their keys almost never
// share the top 32 bits (sign, exponent and 20 bits of mantissa) unless
// they are equal. So the keys are sorted on those four bytes alone, and an
// insertion pass, stable, orders the rare keys that share them. Where they
// are not rare (values packed within a relative 1e-6), the full sort runs.
constexpr int kPrefixDigit = 4;
inline bool SamePrefix(std::uint64_t a, std::uint64_t b) {
  return (a >> 32) == (b >> 32);
}
// Whether the keys sorted on their prefix are worth an insertion pass: few
// neighbours share a prefix without being equal.
bool FewCollisions(const std::uint64_t* keys, int n) {
  int collisions = 0;
  for (int i = 1; i < n; ++i)
    collisions += SamePrefix(keys[i - 1], keys[i]) && keys[i - 1] != keys[i];
  return collisions <= n / 32;
}
// Stable insertion sort of keys sorted on their prefix (`move_back(i, j)`
// moves the payload of slot i to slot j < i, shifting j .. i - 1 up).
template <typename MoveBack>
void FinishPrefixSort(std::uint64_t* keys, int n, MoveBack move_back) {
  for (int i = 1; i < n; ++i) {
    const std::uint64_t k = keys[i];
    if (keys[i - 1] <= k) continue;
    int j = i - 1;
    while (j > 0 && keys[j - 1] > k) --j;
    std::copy_backward(keys + j, keys + i, keys + i + 1);
    keys[j] = k;
    move_back(i, j);
  }
}

}  // namespace

void RadixOrder(const double* values, int n, std::vector<int>* order,
                RadixWorkspace* w) {
  order->resize(n);
  std::iota(order->begin(), order->end(), 0);
  if (n < 2) return;
  w->keys.resize(n);
  w->keys_tmp.resize(n);
  w->index_tmp.resize(n);
  for (int i = 0; i < n; ++i) w->keys[i] = KeyOf(values[i]);
  int* index = order->data();
  int* index_out = w->index_tmp.data();
  auto sort = [&](std::uint64_t* keys, int first_digit) {
    return SortKeys(
        keys, keys == w->keys.data() ? w->keys_tmp.data() : w->keys.data(), n,
        first_digit,
        [&](int i, std::uint32_t slot) { index_out[slot] = index[i]; },
        [&] { std::swap(index, index_out); });
  };
  std::uint64_t* sorted = sort(w->keys.data(), kPrefixDigit);
  if (FewCollisions(sorted, n)) {
    FinishPrefixSort(sorted, n, [&](int i, int j) {
      const int moved = index[i];
      std::copy_backward(index + j, index + i, index + i + 1);
      index[j] = moved;
    });
  } else {
    // Keys sorted on their prefix, ties in index order: the low bytes'
    // passes would need the keys in index order again, so start over.
    for (int i = 0; i < n; ++i) w->keys[i] = KeyOf(values[i]);
    std::iota(order->begin(), order->end(), 0);
    index = order->data();
    index_out = w->index_tmp.data();
    sort(w->keys.data(), 0);
  }
  // After an odd number of passes the result is in the scratch buffer.
  if (index != order->data()) std::copy(index, index + n, order->data());
}

void RadixSort(std::vector<double>* values, RadixWorkspace* w) {
  const int n = static_cast<int>(values->size());
  if (n < 2) return;
  w->keys.resize(n);
  w->keys_tmp.resize(n);
  for (int i = 0; i < n; ++i) w->keys[i] = KeyOf((*values)[i]);
  std::uint64_t* sorted = SortKeys(
      w->keys.data(), w->keys_tmp.data(), n, kPrefixDigit,
      [](int, std::uint32_t) {}, [] {});
  if (FewCollisions(sorted, n)) {
    FinishPrefixSort(sorted, n, [](int, int) {});
  } else {
    // Without a payload the order of ties does not matter, so the full
    // sort may start from the keys as they are.
    std::uint64_t* scratch =
        sorted == w->keys.data() ? w->keys_tmp.data() : w->keys.data();
    sorted = SortKeys(
        sorted, scratch, n, 0, [](int, std::uint32_t) {}, [] {});
  }
  for (int i = 0; i < n; ++i) (*values)[i] = ValueOf(sorted[i]);
}

}  // namespace d2tsc
