#include "estimation/inference/radix_order.h"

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

// The byte histograms of every pass in one read of the keys.
void Count(const std::uint64_t* keys, int n, Histograms* h) {
  for (auto& row : *h) row.fill(0);
  for (int i = 0; i < n; ++i) {
    const std::uint64_t k = keys[i];
    for (int d = 0; d < kDigits; ++d) ++(*h)[d][(k >> (8 * d)) & 0xff];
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

// The byte passes over keys[0, n), skipping those where every key has the
// same byte; move(i, slot) carries key i's payload to its slot and swap()
// swaps the payload's buffers after each pass. Returns the buffer that
// holds the sorted keys (`keys` or `scratch`).
template <typename Move, typename Swap>
std::uint64_t* SortKeys(std::uint64_t* keys, std::uint64_t* scratch, int n,
                        Move move, Swap swap) {
  Histograms h;
  Count(keys, n, &h);
  for (int d = 0; d < kDigits; ++d) {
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
  SortKeys(
      w->keys.data(), w->keys_tmp.data(), n,
      [&](int i, std::uint32_t slot) { index_out[slot] = index[i]; },
      [&] { std::swap(index, index_out); });
  // After an odd number of passes the result is in the scratch buffer.
  if (index != order->data()) std::copy(index, index + n, order->data());
}

void RadixSort(std::vector<double>* values, RadixWorkspace* w) {
  const int n = static_cast<int>(values->size());
  if (n < 2) return;
  w->keys.resize(n);
  w->keys_tmp.resize(n);
  for (int i = 0; i < n; ++i) w->keys[i] = KeyOf((*values)[i]);
  const std::uint64_t* sorted = SortKeys(
      w->keys.data(), w->keys_tmp.data(), n, [](int, std::uint32_t) {}, [] {});
  for (int i = 0; i < n; ++i) (*values)[i] = ValueOf(sorted[i]);
}

}  // namespace d2tsc
