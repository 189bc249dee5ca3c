#include "data/annotate/voxelize.h"

#include <cmath>
#include <stdexcept>

namespace hocc::annotate {

namespace {
constexpr uint64_t kEmpty = ~uint64_t(0);
constexpr int64_t kHalfRange = int64_t(1) << 20;

inline uint64_t mix(uint64_t x) {  // splitmix64 finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}
}  // namespace

uint8_t majority_label(const ClassSet& classes, const uint32_t* counts) {
  const int n = classes.num_ids();
  int best = -1;
  uint32_t best_n = 0;
  for (int c = 0; c < n; ++c)  // ascending ids + strict '>' = the lower id wins a tie
    if (counts[c] > best_n) {
      best_n = counts[c];
      best = c;
    }
  if (best >= 0) return static_cast<uint8_t>(best);
  if (counts[n] > 0) return classes.ignore_id;
  return classes.free_id;
}

CellCloud::CellCloud(double cell_m, int num_slots) : cell_m_(cell_m), num_slots_(num_slots) {
  if (!(cell_m > 0) || num_slots <= 0) throw std::invalid_argument("CellCloud: cell size and slots must be positive");
  keys_.assign(1024, kEmpty);
  slots_.assign(1024, 0);
}

void CellCloud::grow() {
  std::vector<uint64_t> old_keys = std::move(keys_);
  std::vector<uint32_t> old_slots = std::move(slots_);
  keys_.assign(old_keys.size() * 2, kEmpty);
  slots_.assign(old_keys.size() * 2, 0);
  const size_t mask = keys_.size() - 1;
  for (size_t i = 0; i < old_keys.size(); ++i) {
    if (old_keys[i] == kEmpty) continue;
    size_t h = mix(old_keys[i]) & mask;
    while (keys_[h] != kEmpty) h = (h + 1) & mask;
    keys_[h] = old_keys[i];
    slots_[h] = old_slots[i];
  }
}

size_t CellCloud::find_or_insert(uint64_t key) {
  if (keys_.empty()) throw std::logic_error("CellCloud used before construction");
  if (2 * (sum_.size() + 1) > keys_.size()) grow();
  const size_t mask = keys_.size() - 1;
  size_t h = mix(key) & mask;
  while (true) {
    if (keys_[h] == key) return slots_[h];
    if (keys_[h] == kEmpty) break;
    h = (h + 1) & mask;
  }
  const size_t idx = sum_.size();
  keys_[h] = key;
  slots_[h] = static_cast<uint32_t>(idx);
  sum_.emplace_back(0, 0, 0);
  n_.push_back(0);
  counts_.resize(counts_.size() + num_slots_, 0);
  return idx;
}

bool CellCloud::add(const Eigen::Vector3d& p, int slot) {
  const double inv = 1.0 / cell_m_;
  int64_t c[3];
  for (int k = 0; k < 3; ++k) {
    const double f = std::floor(p[k] * inv);
    if (!(f > -double(kHalfRange) && f < double(kHalfRange))) return false;  // also rejects NaN
    c[k] = int64_t(f) + kHalfRange;
  }
  const uint64_t key = (uint64_t(c[0]) << 42) | (uint64_t(c[1]) << 21) | uint64_t(c[2]);
  const size_t i = find_or_insert(key);
  sum_[i] += p;
  n_[i] += 1;
  counts_[i * num_slots_ + slot] += 1;
  ++num_points_;
  return true;
}

void CellCloud::merge(const CellCloud& o) {
  if (o.num_slots_ != num_slots_) throw std::logic_error("CellCloud::merge: slot counts differ");
  for (size_t j = 0; j < o.size(); ++j) {
    const Eigen::Vector3d c = o.sum_[j] / double(o.n_[j]);
    const double inv = 1.0 / cell_m_;
    int64_t q[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const double f = std::floor(c[k] * inv);
      ok = ok && f > -double(kHalfRange) && f < double(kHalfRange);
      q[k] = ok ? int64_t(f) + kHalfRange : 0;
    }
    if (!ok) continue;
    const uint64_t key = (uint64_t(q[0]) << 42) | (uint64_t(q[1]) << 21) | uint64_t(q[2]);
    const size_t i = find_or_insert(key);
    sum_[i] += o.sum_[j];
    n_[i] += o.n_[j];
    for (int s = 0; s < num_slots_; ++s) counts_[i * num_slots_ + s] += o.counts_[j * num_slots_ + s];
    num_points_ += o.n_[j];
  }
}

std::vector<Eigen::Vector3f> CellCloud::centroids() const {
  std::vector<Eigen::Vector3f> out(size());
  for (size_t i = 0; i < size(); ++i) out[i] = centroid(i);
  return out;
}

VoxelVoter::VoxelVoter(const GridSpec& grid, const ClassSet& classes)
    : grid_(grid), classes_(&classes), min_(grid.min_m.cast<float>()), inv_voxel_(float(1.0 / grid.voxel_m)) {
  head_.assign(grid.num_voxels(), -1);
  const int S = classes.num_ids() + 1;
  unit_.assign(size_t(S) * S, 0);
  for (int s = 0; s < S; ++s) unit_[size_t(s) * S + s] = 1;
}

void VoxelVoter::reset() {
  for (uint32_t v : touched_) head_[v] = -1;
  touched_.clear();
  next_.clear();
  what_.clear();
}

int64_t VoxelVoter::flat_of(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f q = (p - min_) * inv_voxel_;
  // floor via comparison: q may be slightly negative; NaN fails every comparison.
  if (!(q.x() >= 0 && q.y() >= 0 && q.z() >= 0)) return -1;
  const int i = int(q.x()), j = int(q.y()), k = int(q.z());
  if (i >= grid_.dims.x() || j >= grid_.dims.y() || k >= grid_.dims.z()) return -1;
  return int64_t(grid_.flat(i, j, k));
}

void VoxelVoter::push(int64_t flat, const uint32_t* counts) {
  const int32_t e = static_cast<int32_t>(what_.size());
  what_.push_back(counts);
  if (head_[flat] < 0) touched_.push_back(static_cast<uint32_t>(flat));
  next_.push_back(head_[flat]);
  head_[flat] = e;
}

bool VoxelVoter::add_point(const Eigen::Vector3f& p, uint8_t label) {
  const int64_t f = flat_of(p);
  if (f < 0) return false;
  const int S = classes_->num_ids() + 1;
  push(f, &unit_[size_t(label_slot(*classes_, label)) * S]);
  return true;
}

bool VoxelVoter::add_counts(const Eigen::Vector3f& p, const uint32_t* counts) {
  const int64_t f = flat_of(p);
  if (f < 0) return false;
  push(f, counts);
  return true;
}

size_t VoxelVoter::finish(std::vector<uint8_t>* sem) const {
  sem->assign(grid_.num_voxels(), classes_->free_id);
  const int S = classes_->num_ids() + 1;
  std::vector<uint32_t> acc(S);
  for (uint32_t v : touched_) {
    std::fill(acc.begin(), acc.end(), 0);
    for (int32_t e = head_[v]; e >= 0; e = next_[e])
      for (int s = 0; s < S; ++s) acc[s] += what_[e][s];
    (*sem)[v] = majority_label(*classes_, acc.data());
  }
  return touched_.size();
}

std::vector<uint8_t> voxelize_points(const GridSpec& grid, const ClassSet& classes,
                                     const std::vector<Eigen::Vector3f>& p, const std::vector<uint8_t>& labels) {
  if (p.size() != labels.size()) throw std::invalid_argument("voxelize_points: points and labels differ in size");
  VoxelVoter v(grid, classes);
  for (size_t i = 0; i < p.size(); ++i) v.add_point(p[i], labels[i]);
  std::vector<uint8_t> sem;
  v.finish(&sem);
  return sem;
}

}  // namespace hocc::annotate
