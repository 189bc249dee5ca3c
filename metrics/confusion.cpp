#include "metrics/confusion.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.h"
#include "metrics/numpy_sum.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hocc::metrics {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

std::string to_string(MaskPolicy m) {
  switch (m) {
    case MaskPolicy::kCamera: return "camera";
    case MaskPolicy::kLidar: return "lidar";
    case MaskPolicy::kNone: return "none";
    case MaskPolicy::kCameraAndLidar: return "camera_and_lidar";
  }
  return "?";
}

MaskPolicy mask_policy_from_string(const std::string& s, const std::string& where) {
  if (s == "camera") return MaskPolicy::kCamera;
  if (s == "lidar") return MaskPolicy::kLidar;
  if (s == "none") return MaskPolicy::kNone;
  if (s == "camera_and_lidar") return MaskPolicy::kCameraAndLidar;
  throw InputError(
      where_what(where, "unknown mask policy '" + s + "' (expected camera, lidar, none, camera_and_lidar)"));
}

std::string to_string(NanRule r) { return r == NanRule::kCvpr2023 ? "cvpr2023" : "sparseocc"; }

NanRule nan_rule_from_string(const std::string& s, const std::string& where) {
  if (s == "cvpr2023") return NanRule::kCvpr2023;
  if (s == "sparseocc") return NanRule::kSparseOcc;
  throw InputError(where_what(where, "unknown NaN rule '" + s + "' (expected cvpr2023 or sparseocc)"));
}

ConfusionAccumulator::ConfusionAccumulator(int num_ids, int free_id) : num_ids_(num_ids), free_id_(free_id) {
  if (num_ids <= 0 || num_ids > 255) throw std::invalid_argument("ConfusionAccumulator: num_ids must be 1..255");
  if (free_id < 0 || free_id >= num_ids) throw std::invalid_argument("ConfusionAccumulator: free_id out of range");
  hist_.assign(size_t(num_ids) * cols(), 0);
}

void ConfusionAccumulator::update(const uint8_t* gt, const uint8_t* pred, const uint8_t* mc, const uint8_t* ml,
                                  size_t n, MaskPolicy policy) {
  if ((policy == MaskPolicy::kCamera || policy == MaskPolicy::kCameraAndLidar) && !mc)
    throw std::invalid_argument("ConfusionAccumulator::update: camera mask required");
  if ((policy == MaskPolicy::kLidar || policy == MaskPolicy::kCameraAndLidar) && !ml)
    throw std::invalid_argument("ConfusionAccumulator::update: lidar mask required");
  const uint8_t K = static_cast<uint8_t>(num_ids_);
  const uint8_t F = static_cast<uint8_t>(free_id_);
  const size_t C = cols();
  // Two sub-histograms break the store-to-load chain on runs of equal bins.
  std::vector<uint64_t> h2(hist_.size() * 2, 0);
  uint64_t* ha = h2.data();
  uint64_t* hb = h2.data() + hist_.size();
  uint64_t free_free = 0;
  auto sel = [&](size_t i) -> bool {
    switch (policy) {
      case MaskPolicy::kCamera: return mc[i] != 0;
      case MaskPolicy::kLidar: return ml[i] != 0;
      case MaskPolicy::kNone: return true;
      case MaskPolicy::kCameraAndLidar: return mc[i] != 0 && ml[i] != 0;
    }
    return false;
  };
  auto add = [&](size_t i, uint64_t* h) {
    const uint8_t g = gt[i];
    if (g >= K) return;  // GT ignore (255) and out-of-range ids are dropped
    const uint8_t p = pred[i] < K ? pred[i] : K;
    h[size_t(g) * C + p]++;
  };
  size_t i = 0;
#if defined(__SSE2__)
  // 16 voxels at a time: masked-out voxels and free/free pairs (the bulk of a grid) are counted
  // with a compare + popcount; only the rest goes through the histogram.
  const __m128i vf = _mm_set1_epi8(static_cast<char>(F));
  const __m128i zero = _mm_setzero_si128();
  for (; i + 16 <= n; i += 16) {
    const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(gt + i));
    const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pred + i));
    unsigned m;
    switch (policy) {
      case MaskPolicy::kCamera:
        m = ~_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(mc + i)), zero)) &
            0xFFFFu;
        break;
      case MaskPolicy::kLidar:
        m = ~_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ml + i)), zero)) &
            0xFFFFu;
        break;
      case MaskPolicy::kCameraAndLidar:
        m = ~_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(mc + i)), zero)) &
            ~_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ml + i)), zero)) &
            0xFFFFu;
        break;
      default: m = 0xFFFFu; break;
    }
    if (!m) continue;
    const unsigned ff =
        static_cast<unsigned>(_mm_movemask_epi8(_mm_and_si128(_mm_cmpeq_epi8(g, vf), _mm_cmpeq_epi8(p, vf))));
    free_free += static_cast<uint64_t>(__builtin_popcount(m & ff));
    unsigned rest = m & ~ff;
    bool flip = false;
    while (rest) {
      const int b = __builtin_ctz(rest);
      rest &= rest - 1;
      add(i + b, flip ? hb : ha);
      flip = !flip;
    }
  }
#endif
  for (; i < n; ++i)
    if (sel(i)) add(i, ha);
  for (size_t k = 0; k < hist_.size(); ++k) hist_[k] += ha[k] + hb[k];
  hist_[size_t(F) * C + F] += free_free;
}

void ConfusionAccumulator::merge(const ConfusionAccumulator& o) {
  if (num_ids_ == 0 && hist_.empty()) {
    *this = o;
    return;
  }
  if (o.num_ids_ != num_ids_ || o.free_id_ != free_id_)
    throw std::invalid_argument("ConfusionAccumulator::merge: different class sets");
  for (size_t k = 0; k < hist_.size(); ++k) hist_[k] += o.hist_[k];
}

uint64_t ConfusionAccumulator::row_sum(int g) const {
  uint64_t s = 0;
  for (size_t p = 0; p < cols(); ++p) s += hist_[size_t(g) * cols() + p];
  return s;
}
uint64_t ConfusionAccumulator::col_sum(int p) const {
  uint64_t s = 0;
  for (int g = 0; g < num_ids_; ++g) s += hist_[size_t(g) * cols() + p];
  return s;
}
uint64_t ConfusionAccumulator::total() const {
  uint64_t s = 0;
  for (uint64_t v : hist_) s += v;
  return s;
}

std::array<uint64_t, 4> ConfusionAccumulator::geometric_hist() const {
  std::array<uint64_t, 4> h{0, 0, 0, 0};
  for (int g = 0; g < num_ids_; ++g)
    for (size_t p = 0; p < cols(); ++p) {
      const int gi = g == free_id_ ? 1 : 0;
      const int pi = (int(p) == free_id_) ? 1 : 0;  // the invalid column counts as occupied
      h[gi * 2 + pi] += hist_[size_t(g) * cols() + p];
    }
  return h;
}

ConfusionResult ConfusionAccumulator::compute(const std::vector<int>& evaluated, NanRule rule) const {
  ConfusionResult r;
  r.iou.assign(num_ids_, kNaN);
  r.precision.assign(num_ids_, kNaN);
  r.recall.assign(num_ids_, kNaN);
  for (int c = 0; c < num_ids_; ++c) {
    const double tp = static_cast<double>(count(c, c));
    const double row = static_cast<double>(row_sum(c));
    const double col = static_cast<double>(col_sum(c));
    const double den = row + col - tp;
    if (rule == NanRule::kSparseOcc) r.iou[c] = row == 0 ? kNaN : tp / den;
    else r.iou[c] = den == 0 ? kNaN : tp / den;
    if (col > 0) r.precision[c] = tp / col;
    if (row > 0) r.recall[c] = tp / row;
  }
  std::vector<double> ev;
  for (int c : evaluated) {
    if (c < 0 || c >= num_ids_) throw std::invalid_argument("ConfusionAccumulator::compute: evaluated id out of range");
    ev.push_back(r.iou[c]);
  }
  r.miou = nanmean(ev);
  const auto gh = geometric_hist();
  const double g_den = double(gh[0]) + double(gh[1]) + double(gh[2]);
  r.geometric_iou = g_den == 0 ? kNaN : double(gh[0]) / g_den;
  const double f_den = double(gh[3]) + double(gh[1]) + double(gh[2]);
  r.free_iou = f_den == 0 ? kNaN : double(gh[3]) / f_den;
  return r;
}

nlohmann::json ConfusionAccumulator::to_json() const {
  nlohmann::json j;
  j["num_ids"] = num_ids_;
  j["free_id"] = free_id_;
  nlohmann::json rows = nlohmann::json::array();
  for (int g = 0; g < num_ids_; ++g) {
    nlohmann::json row = nlohmann::json::array();
    for (size_t p = 0; p < cols(); ++p) row.push_back(hist_[size_t(g) * cols() + p]);
    rows.push_back(row);
  }
  j["hist"] = rows;
  return j;
}

ConfusionAccumulator ConfusionAccumulator::from_json(const nlohmann::json& j, const std::string& where) {
  try {
    ConfusionAccumulator a(j.at("num_ids").get<int>(), j.at("free_id").get<int>());
    const auto& rows = j.at("hist");
    if (!rows.is_array() || rows.size() != size_t(a.num_ids_))
      throw InputError(where_what(where, "hist must have num_ids rows"));
    for (int g = 0; g < a.num_ids_; ++g) {
      const auto& row = rows[g];
      if (!row.is_array() || row.size() != a.cols())
        throw InputError(where_what(where, "hist row " + std::to_string(g) + " must have num_ids + 1 columns"));
      for (size_t p = 0; p < a.cols(); ++p) a.hist_[size_t(g) * a.cols() + p] = row[p].get<uint64_t>();
    }
    return a;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where_what(where, std::string("malformed confusion matrix: ") + e.what()));
  } catch (const std::invalid_argument& e) {
    throw InputError(where_what(where, e.what()));
  }
}

double nanmean(const std::vector<double>& v) {
  std::vector<double> vals;
  size_t n = 0;
  for (double x : v) {
    vals.push_back(std::isnan(x) ? 0.0 : x);
    if (!std::isnan(x)) ++n;
  }
  if (n == 0) return kNaN;
  return numpy_sum(vals.data(), vals.size()) / static_cast<double>(n);
}

}  // namespace hocc::metrics
