// numpy's pairwise summation (np.sum / np.add.reduce of a contiguous 1-D array), so that sums
// of float32 values (AVE flow errors) and nanmeans round exactly as the reference does.
// For n < 8: sequential; n <= 128: eight interleaved partial sums combined as
// ((r0+r1)+(r2+r3))+((r4+r5)+(r6+r7)) plus the tail; larger: split at n/2 rounded down to a
// multiple of 8 and recurse. The accumulator has the element type (float32 stays float32).
#pragma once

#include <cstddef>

namespace hocc::metrics {

template <typename T>
T numpy_pairwise_sum(const T* a, size_t n) {
  if (n < 8) {
    T res = T(0);
    for (size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    T r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    size_t i;
    for (i = 8; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    T res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return numpy_pairwise_sum(a, n2) + numpy_pairwise_sum(a + n2, n - n2);
}

/// np.sum of a contiguous array: the reduction starts from the identity 0 and adds the pairwise sum.
template <typename T>
T numpy_sum(const T* a, size_t n) {
  return T(0) + numpy_pairwise_sum(a, n);
}

}  // namespace hocc::metrics
