#include "metrics/instances.h"

#include <array>

namespace hocc::metrics {

std::vector<int32_t> connected_instances(const uint8_t* semantics, const Eigen::Vector3i& dims,
                                         const std::vector<int>& thing_ids) {
  const int64_t X = dims.x(), Y = dims.y(), Z = dims.z(), n = X * Y * Z;
  std::vector<int32_t> inst(size_t(n), 0);
  std::array<bool, 256> thing{};
  for (int c : thing_ids)
    if (c >= 0 && c < 256) thing[size_t(c)] = true;
  std::vector<int64_t> stack;
  int32_t next = 0;
  for (int64_t start = 0; start < n; ++start) {
    const uint8_t c = semantics[start];
    if (!thing[c] || inst[size_t(start)] != 0) continue;
    inst[size_t(start)] = ++next;
    stack.assign(1, start);
    while (!stack.empty()) {  // depth-first flood fill of the component
      const int64_t v = stack.back();
      stack.pop_back();
      const int64_t i = v / (Y * Z), j = (v / Z) % Y, k = v % Z;
      const std::array<std::pair<bool, int64_t>, 6> nb{{{i > 0, v - Y * Z},
                                                        {i + 1 < X, v + Y * Z},
                                                        {j > 0, v - Z},
                                                        {j + 1 < Y, v + Z},
                                                        {k > 0, v - 1},
                                                        {k + 1 < Z, v + 1}}};
      for (const auto& [inside, w] : nb)
        if (inside && semantics[w] == c && inst[size_t(w)] == 0) {
          inst[size_t(w)] = next;
          stack.push_back(w);
        }
    }
  }
  return inst;
}

}  // namespace hocc::metrics
