#include "metrics/ray_iou.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "core/error.h"
#include "metrics/confusion.h"
#include "metrics/numpy_sum.h"

namespace hocc::metrics {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwo64 = 18446744073709551616.0;

std::vector<float> to_f32(const std::vector<double>& t) {
  std::vector<float> f;
  for (double x : t) f.push_back(static_cast<float>(x));
  return f;
}

template <typename T>
std::vector<T> json_vec(const nlohmann::json& j, const char* key, size_t n, const std::string& where) {
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != n)
    throw InputError(where_what(where, std::string(key) + " must be an array of " + std::to_string(n) + " values"));
  std::vector<T> v;
  for (const auto& x : a) v.push_back(x.get<T>());
  return v;
}

nlohmann::json fixed_json(const std::vector<FixedSum>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& x : v) a.push_back(x.to_string());
  return a;
}

std::vector<FixedSum> fixed_from(const nlohmann::json& j, const char* key, size_t n, const std::string& where) {
  const auto s = json_vec<std::string>(j, key, n, where);
  std::vector<FixedSum> v;
  for (const auto& x : s) v.push_back(FixedSum::from_string(x, where));
  return v;
}

template <typename F>
auto json_guard(const std::string& where, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where_what(where, std::string("malformed tally: ") + e.what()));
  } catch (const std::invalid_argument& e) {
    throw InputError(where_what(where, e.what()));
  }
}
}  // namespace

// ---------------------------------------------------------------- FixedSum
void FixedSum::add(double x) {
  if (!std::isfinite(x) || x < 0 || x >= 9.2e18) throw std::invalid_argument("FixedSum::add: value out of range");
  // split into integer and fraction so that the 2^-64 rounding is exact in double
  const double ip = std::floor(x);
  const double frac = x - ip;
  const unsigned __int128 fi = static_cast<unsigned __int128>(std::nearbyint(std::ldexp(frac, 64)));
  v_ += (static_cast<__int128>(static_cast<uint64_t>(ip)) << 64) + static_cast<__int128>(fi);
}

double FixedSum::value() const {
  const unsigned __int128 u = static_cast<unsigned __int128>(v_);
  const uint64_t hi = static_cast<uint64_t>(u >> 64), lo = static_cast<uint64_t>(u);
  return static_cast<double>(hi) + static_cast<double>(lo) / kTwo64;
}

std::string FixedSum::to_string() const {
  unsigned __int128 u = static_cast<unsigned __int128>(v_);
  if (u == 0) return "0";
  std::string s;
  while (u) {
    s.push_back(static_cast<char>('0' + int(u % 10)));
    u /= 10;
  }
  std::reverse(s.begin(), s.end());
  return s;
}

FixedSum FixedSum::from_string(const std::string& s, const std::string& where) {
  if (s.empty() || s.size() > 39) throw InputError(where_what(where, "bad fixed-point sum '" + s + "'"));
  unsigned __int128 u = 0;
  for (char c : s) {
    if (c < '0' || c > '9') throw InputError(where_what(where, "bad fixed-point sum '" + s + "'"));
    u = u * 10 + unsigned(c - '0');
  }
  FixedSum f;
  f.v_ = static_cast<__int128>(u);
  return f;
}

// ---------------------------------------------------------------- half
float round_to_half(float x) {
  // IEEE binary16 round-to-nearest-even, via the bit pattern (no F16C dependency).
  uint32_t b;
  std::memcpy(&b, &x, 4);
  const uint32_t sign = b & 0x80000000u;
  uint32_t a = b & 0x7FFFFFFFu;
  float out;
  if (a >= 0x7F800000u) return x;  // inf / nan
  if (a >= 0x477FF000u) {          // rounds to >= 65520 -> inf
    uint32_t r = sign | 0x7F800000u;
    std::memcpy(&out, &r, 4);
    return out;
  }
  const float ax = std::abs(x);
  if (a < 0x38800000u) {  // below the smallest normal half (2^-14): subnormal grid of 2^-24
    const float q = std::nearbyint(ax * 16777216.0f) / 16777216.0f;  // exact scaling by powers of 2
    return sign ? -q : q;
  }
  // normal: keep 10 mantissa bits, round half to even
  const uint32_t lsb = (a >> 13) & 1u;
  a = (a + 0x0FFFu + lsb) & ~0x1FFFu;
  uint32_t r = sign | a;
  std::memcpy(&out, &r, 4);
  return out;
}

// ---------------------------------------------------------------- RayTally
RayTally::RayTally(int num_ids, int free_id, std::vector<double> thresholds)
    : num_ids_(num_ids), free_id_(free_id), thresholds_(std::move(thresholds)) {
  if (num_ids <= 0 || num_ids > 255 || free_id < 0 || free_id >= num_ids)
    throw std::invalid_argument("RayTally: bad class ids");
  if (thresholds_.empty()) throw std::invalid_argument("RayTally: no thresholds");
  thr_f_ = to_f32(thresholds_);
  gt_cnt_.assign(num_ids, 0);
  pred_cnt_.assign(num_ids, 0);
  tp_.assign(thresholds_.size() * num_ids, 0);
}

void RayTally::update(const RayHit* gt, const RayHit* pred, size_t n, const uint8_t* keep, bool f16) {
  const int K = num_ids_;
  const uint8_t F = static_cast<uint8_t>(free_id_);
  const size_t T = thr_f_.size();
  for (size_t k = 0; k < n; ++k) {
    const uint8_t g = gt[k].label;
    if (g == F) continue;
    if (keep && !keep[k]) continue;
    ++rows_;
    const uint8_t p = pred[k].label;
    if (g < K) gt_cnt_[g]++;
    if (p < K) pred_cnt_[p]++;
    if (g == p && g < K) {
      float gd = gt[k].depth_m, pd = pred[k].depth_m;
      if (f16) {
        gd = round_to_half(gd);
        pd = round_to_half(pd);
      }
      const float l1 = std::abs(pd - gd);
      for (size_t t = 0; t < T; ++t)
        if (l1 < thr_f_[t]) tp_[t * K + g]++;
    }
  }
}

void RayTally::merge(const RayTally& o) {
  if (num_ids_ == 0) {
    *this = o;
    return;
  }
  if (o.num_ids_ != num_ids_ || o.free_id_ != free_id_ || o.thresholds_ != thresholds_)
    throw std::invalid_argument("RayTally::merge: different configurations");
  for (int c = 0; c < num_ids_; ++c) {
    gt_cnt_[c] += o.gt_cnt_[c];
    pred_cnt_[c] += o.pred_cnt_[c];
  }
  for (size_t i = 0; i < tp_.size(); ++i) tp_[i] += o.tp_[i];
  rows_ += o.rows_;
}

RayIoUResult RayTally::compute(const std::vector<int>& evaluated) const {
  RayIoUResult r;
  r.thresholds = thresholds_;
  std::vector<double> all;
  for (size_t t = 0; t < thresholds_.size(); ++t) {
    std::vector<double> row(num_ids_, kNaN), ev;
    for (int c = 0; c < num_ids_; ++c) {
      const double tp = double(tp_[t * num_ids_ + c]);
      const double den = double(gt_cnt_[c]) + double(pred_cnt_[c]) - tp;
      row[c] = den == 0 ? kNaN : tp / den;
    }
    for (int c : evaluated) {
      if (c < 0 || c >= num_ids_) throw std::invalid_argument("RayTally::compute: evaluated id out of range");
      ev.push_back(row[c]);
      all.push_back(row[c]);
    }
    r.ray_iou_at.push_back(nanmean(ev));
    r.iou.push_back(row);
  }
  r.ray_iou = nanmean(all);
  return r;
}

nlohmann::json RayTally::to_json() const {
  nlohmann::json j;
  j["num_ids"] = num_ids_;
  j["free_id"] = free_id_;
  j["thresholds_m"] = thresholds_;
  j["rows"] = rows_;
  j["gt_cnt"] = gt_cnt_;
  j["pred_cnt"] = pred_cnt_;
  nlohmann::json tp = nlohmann::json::array();
  for (size_t t = 0; t < thresholds_.size(); ++t)
    tp.push_back(std::vector<uint64_t>(tp_.begin() + t * num_ids_, tp_.begin() + (t + 1) * num_ids_));
  j["tp_cnt"] = tp;
  return j;
}

RayTally RayTally::from_json(const nlohmann::json& j, const std::string& where) {
  return json_guard(where, [&]() {
    RayTally r(j.at("num_ids").get<int>(), j.at("free_id").get<int>(), j.at("thresholds_m").get<std::vector<double>>());
    r.rows_ = j.at("rows").get<uint64_t>();
    r.gt_cnt_ = json_vec<uint64_t>(j, "gt_cnt", r.num_ids_, where);
    r.pred_cnt_ = json_vec<uint64_t>(j, "pred_cnt", r.num_ids_, where);
    const auto& tp = j.at("tp_cnt");
    if (!tp.is_array() || tp.size() != r.thresholds_.size())
      throw InputError(where_what(where, "tp_cnt must have one row per threshold"));
    for (size_t t = 0; t < tp.size(); ++t) {
      const auto row = tp[t].get<std::vector<uint64_t>>();
      if (row.size() != size_t(r.num_ids_)) throw InputError(where_what(where, "tp_cnt row of wrong length"));
      std::copy(row.begin(), row.end(), r.tp_.begin() + t * r.num_ids_);
    }
    return r;
  });
}

// ---------------------------------------------------------------- RayPQ
RayPQTally::RayPQTally(int num_ids, int free_id, std::vector<double> thresholds, std::vector<int> thing_ids,
                       int min_points)
    : num_ids_(num_ids),
      free_id_(free_id),
      min_points_(min_points),
      thresholds_(std::move(thresholds)),
      thing_ids_(std::move(thing_ids)) {
  if (num_ids <= 0 || num_ids > 255 || free_id < 0 || free_id >= num_ids)
    throw std::invalid_argument("RayPQTally: bad class ids");
  const size_t n = thresholds_.size() * num_ids;
  tp_.assign(n, 0);
  fp_.assign(n, 0);
  fn_.assign(n, 0);
  iou_sum_.assign(n, FixedSum());
}

void RayPQTally::update(const RayHit* gt, const RayHit* pred, size_t n, const int32_t* inst_grid_gt,
                        const int32_t* inst_grid_pred) {
  const int F = free_id_;
  // kept rows
  std::vector<int> sg, sp;
  std::vector<int64_t> ig, ip;
  std::vector<float> l1;
  for (size_t k = 0; k < n; ++k) {
    if (gt[k].label == F) continue;
    sg.push_back(gt[k].label);
    sp.push_back(pred[k].label);
    ig.push_back(inst_grid_gt[gt[k].voxel]);
    ip.push_back(inst_grid_pred[pred[k].voxel]);
    l1.push_back(std::abs(pred[k].depth_m - gt[k].depth_m));
  }
  const size_t m = sg.size();
  // Ids from files can be any int32: compressed to ranks (order kept, 0 stays 0 for the ground
  // truth), so that the tables below are bounded by the rows and no pred id reaches the combined
  // key's offset. Only segment identity matters, so the result is the reference's.
  auto compress = [](std::vector<int64_t>& ids, int64_t first) {
    std::vector<int64_t> u;
    for (int64_t v : ids)
      if (v >= first) u.push_back(v);
    std::sort(u.begin(), u.end());
    u.erase(std::unique(u.begin(), u.end()), u.end());
    for (int64_t& v : ids)
      if (v >= first) v = first + (std::lower_bound(u.begin(), u.end(), v) - u.begin());
  };
  compress(ig, 1);
  compress(ip, 0);
  // 1. class of each GT instance id (unique labels of its rows: exactly one -> it, else free)
  int64_t max_id = 0;
  for (int64_t v : ig) max_id = std::max(max_id, v);
  std::vector<int> cls_of(size_t(max_id) + 1, -1);  // -1 = no row yet, -2 = several labels
  for (size_t k = 0; k < m; ++k) {
    if (ig[k] < 1) continue;
    int& c = cls_of[size_t(ig[k])];
    if (c == -1) c = sg[k];
    else if (c != sg[k]) c = -2;
  }
  cls_of[0] = F;
  for (auto& c : cls_of)
    if (c < 0) c = F;
  // 2. new ids from 1, class by class
  std::vector<int64_t> fin(m, 0);
  std::vector<char> present(num_ids_, 0);
  for (size_t k = 0; k < m; ++k)
    if (sg[k] < num_ids_) present[sg[k]] = 1;
  int64_t count = 1;
  std::vector<int64_t> new_id_of(size_t(max_id) + 1, 0);
  for (int c = 0; c < num_ids_; ++c) {
    if (c == F || !present[c]) continue;
    const bool thing = std::find(thing_ids_.begin(), thing_ids_.end(), c) != thing_ids_.end();
    if (thing) {
      std::fill(new_id_of.begin(), new_id_of.end(), 0);
      bool any = false;
      for (size_t id = 0; id < cls_of.size(); ++id)
        if (cls_of[id] == c) {
          new_id_of[id] = count++;
          any = true;
        }
      if (any)
        for (size_t k = 0; k < m; ++k)
          if (ig[k] >= 0 && ig[k] <= max_id && cls_of[size_t(ig[k])] == c) fin[k] = new_id_of[size_t(ig[k])];
    } else {
      const int64_t id = count++;
      for (size_t k = 0; k < m; ++k)
        if (sg[k] == c) fin[k] = id;
    }
  }
  // 3. segments and matching per threshold and class (ids shifted by one: 0 stays "ignore")
  const int64_t kOff = std::max<int64_t>(65536, int64_t(m) + 2);  // the reference's 65536 unless more rows
  for (size_t t = 0; t < thresholds_.size(); ++t) {
    const float thr = static_cast<float>(thresholds_[t]);
    for (int cl = 0; cl < num_ids_; ++cl) {
      if (cl == F) continue;
      std::map<int64_t, int64_t> area_p, area_g, combo;
      for (size_t k = 0; k < m; ++k) {
        const int64_t pid = sp[k] == cl ? ip[k] + 1 : 0;
        const int64_t gid = sg[k] == cl ? fin[k] + 1 : 0;
        if (pid > 0) area_p[pid]++;
        if (gid > 0) area_g[gid]++;
        if (pid > 0 && gid > 0 && l1[k] < thr) combo[pid + kOff * gid]++;
      }
      std::map<int64_t, bool> matched_p, matched_g;
      const size_t ti = t * num_ids_ + cl;
      std::vector<double> ious;
      for (const auto& [key, inter] : combo) {
        const int64_t gid = key / kOff, pid = key % kOff;
        const double uni = double(area_g[gid] + area_p[pid] - inter);
        const double iou = double(inter) / uni;
        if (iou > 0.5) {
          tp_[ti]++;
          iou_sum_[ti].add(iou);
          matched_g[gid] = true;
          matched_p[pid] = true;
        }
      }
      for (const auto& [id, a] : area_g)
        if (a >= min_points_ && !matched_g.count(id)) fn_[ti]++;
      for (const auto& [id, a] : area_p)
        if (a >= min_points_ && !matched_p.count(id)) fp_[ti]++;
    }
  }
}

void RayPQTally::merge(const RayPQTally& o) {
  if (num_ids_ == 0) {
    *this = o;
    return;
  }
  if (o.num_ids_ != num_ids_ || o.free_id_ != free_id_ || o.thresholds_ != thresholds_ || o.thing_ids_ != thing_ids_)
    throw std::invalid_argument("RayPQTally::merge: different configurations");
  for (size_t i = 0; i < tp_.size(); ++i) {
    tp_[i] += o.tp_[i];
    fp_[i] += o.fp_[i];
    fn_[i] += o.fn_[i];
    iou_sum_[i].merge(o.iou_sum_[i]);
  }
}

bool RayPQTally::operator==(const RayPQTally& o) const {
  return num_ids_ == o.num_ids_ && thresholds_ == o.thresholds_ && tp_ == o.tp_ && fp_ == o.fp_ && fn_ == o.fn_ &&
         iou_sum_ == o.iou_sum_;
}

RayPQResult RayPQTally::compute(const std::vector<int>& evaluated) const {
  RayPQResult r;
  std::vector<double> all;
  const double eps = 1e-5;
  for (size_t t = 0; t < thresholds_.size(); ++t) {
    std::vector<double> pq(num_ids_, kNaN), sq(num_ids_, kNaN), rq(num_ids_, kNaN), ev;
    for (int c = 0; c < num_ids_; ++c) {
      const size_t i = t * num_ids_ + c;
      const double tp = double(tp_[i]), fp = double(fp_[i]), fn = double(fn_[i]);
      sq[c] = iou_sum_[i].value() / std::max(tp, eps);
      rq[c] = tp / std::max(tp + 0.5 * fp + 0.5 * fn, eps);
      pq[c] = (tp_[i] + fp_[i] + fn_[i]) > 0 ? sq[c] * rq[c] : kNaN;
    }
    for (int c : evaluated) {
      ev.push_back(pq[c]);
      all.push_back(pq[c]);
    }
    r.ray_pq_at.push_back(nanmean(ev));
    r.pq.push_back(pq);
    r.sq.push_back(sq);
    r.rq.push_back(rq);
  }
  r.ray_pq = nanmean(all);
  return r;
}

nlohmann::json RayPQTally::to_json() const {
  nlohmann::json j;
  j["num_ids"] = num_ids_;
  j["free_id"] = free_id_;
  j["thresholds_m"] = thresholds_;
  j["thing_ids"] = thing_ids_;
  j["min_points"] = min_points_;
  j["tp"] = tp_;
  j["fp"] = fp_;
  j["fn"] = fn_;
  j["iou_sum_fixed64"] = fixed_json(iou_sum_);
  return j;
}

RayPQTally RayPQTally::from_json(const nlohmann::json& j, const std::string& where) {
  return json_guard(where, [&]() {
    RayPQTally r(j.at("num_ids").get<int>(), j.at("free_id").get<int>(),
                 j.at("thresholds_m").get<std::vector<double>>(), j.at("thing_ids").get<std::vector<int>>(),
                 j.at("min_points").get<int>());
    const size_t n = r.tp_.size();
    r.tp_ = json_vec<uint64_t>(j, "tp", n, where);
    r.fp_ = json_vec<uint64_t>(j, "fp", n, where);
    r.fn_ = json_vec<uint64_t>(j, "fn", n, where);
    r.iou_sum_ = fixed_from(j, "iou_sum_fixed64", n, where);
    return r;
  });
}

// ---------------------------------------------------------------- Flow
FlowTally::FlowTally(int num_ids, int free_id, std::vector<double> thresholds, std::vector<int> flow_ids,
                     size_t ave_threshold_index, bool server_variant)
    : num_ids_(num_ids),
      free_id_(free_id),
      thresholds_(std::move(thresholds)),
      flow_ids_(std::move(flow_ids)),
      ave_t_(ave_threshold_index),
      server_(server_variant) {
  if (ave_t_ >= thresholds_.size()) throw std::invalid_argument("FlowTally: AVE threshold index out of range");
  sum_.assign(thresholds_.size() * num_ids, FixedSum());
  cnt_.assign(thresholds_.size() * num_ids, 0);
}

void FlowTally::update(const RayHit* gt, const RayHit* pred, size_t n, const float* fg, const float* fp) {
  const int F = free_id_;
  std::vector<size_t> kept;
  for (size_t k = 0; k < n; ++k)
    if (gt[k].label != F) kept.push_back(k);
  auto err = [&](size_t k) {
    float gx = fg[2 * size_t(gt[k].voxel)], gy = fg[2 * size_t(gt[k].voxel) + 1];
    float px = fp[2 * size_t(pred[k].voxel)], py = fp[2 * size_t(pred[k].voxel) + 1];
    if (server_) {
      gx = round_to_half(gx);
      gy = round_to_half(gy);
      px = round_to_half(px);
      py = round_to_half(py);
    }
    const float dx = gx - px, dy = gy - py;
    const float s = dx * dx + dy * dy;  // numpy: add.reduce over the axis of length 2, float32
    return std::sqrt(s);
  };
  std::vector<float> all_err;
  if (server_)
    for (size_t k : kept) all_err.push_back(err(k));
  for (size_t t = 0; t < thresholds_.size(); ++t) {
    const float thr = static_cast<float>(thresholds_[t]);
    for (int c : flow_ids_) {
      std::vector<float> e;
      for (size_t k : kept) {
        if (gt[k].label != c || pred[k].label != c) continue;
        float gd = gt[k].depth_m, pd = pred[k].depth_m;
        if (server_) {
          gd = round_to_half(gd);
          pd = round_to_half(pd);
        }
        if (std::abs(pd - gd) < thr) e.push_back(server_ ? 0.f : err(k));
      }
      if (e.empty()) continue;
      const size_t i = t * num_ids_ + c;
      if (server_) {
        sum_[i].add(static_cast<double>(numpy_sum(all_err.data(), all_err.size())));
        cnt_[i] += all_err.size();
      } else {
        sum_[i].add(static_cast<double>(numpy_sum(e.data(), e.size())));
        cnt_[i] += e.size();
      }
    }
  }
}

void FlowTally::merge(const FlowTally& o) {
  if (num_ids_ == 0) {
    *this = o;
    return;
  }
  if (o.num_ids_ != num_ids_ || o.thresholds_ != thresholds_ || o.flow_ids_ != flow_ids_ || o.server_ != server_)
    throw std::invalid_argument("FlowTally::merge: different configurations");
  for (size_t i = 0; i < sum_.size(); ++i) {
    sum_[i].merge(o.sum_[i]);
    cnt_[i] += o.cnt_[i];
  }
}

bool FlowTally::operator==(const FlowTally& o) const {
  return num_ids_ == o.num_ids_ && thresholds_ == o.thresholds_ && sum_ == o.sum_ && cnt_ == o.cnt_;
}

FlowResult FlowTally::compute(const std::vector<int>& evaluated) const {
  FlowResult r;
  r.ave.assign(num_ids_, kNaN);
  for (int c : flow_ids_) {
    const size_t i = ave_t_ * num_ids_ + c;
    if (cnt_[i] > 0) r.ave[c] = sum_[i].value() / double(cnt_[i]);
  }
  std::vector<double> ev;
  for (int c : evaluated) ev.push_back(r.ave[c]);
  r.mave = nanmean(ev);
  return r;
}

nlohmann::json FlowTally::to_json() const {
  nlohmann::json j;
  j["num_ids"] = num_ids_;
  j["free_id"] = free_id_;
  j["thresholds_m"] = thresholds_;
  j["flow_ids"] = flow_ids_;
  j["ave_threshold_index"] = ave_t_;
  j["server_variant"] = server_;
  j["sum_fixed64"] = fixed_json(sum_);
  j["cnt"] = cnt_;
  return j;
}

FlowTally FlowTally::from_json(const nlohmann::json& j, const std::string& where) {
  return json_guard(where, [&]() {
    FlowTally r(j.at("num_ids").get<int>(), j.at("free_id").get<int>(), j.at("thresholds_m").get<std::vector<double>>(),
                j.at("flow_ids").get<std::vector<int>>(), j.at("ave_threshold_index").get<size_t>(),
                j.at("server_variant").get<bool>());
    r.sum_ = fixed_from(j, "sum_fixed64", r.sum_.size(), where);
    r.cnt_ = json_vec<uint64_t>(j, "cnt", r.cnt_.size(), where);
    return r;
  });
}

double occ_score(double ray_iou, double mave) { return 0.9 * ray_iou + 0.1 * std::max(1.0 - mave, 0.0); }

}  // namespace hocc::metrics
