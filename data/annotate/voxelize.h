// Voxelization by majority vote, and the sparse labelled point accumulation it reads from.
//
// Labels are counted in "slots": slot c for every class id c of the class set except free, and one
// extra slot (ClassSet::num_ids()) for points without a usable class: the ignore id (unlabelled
// points) and points that carry the free id (a point is never free; such a label is an annotation
// error, counted so the voxel stays occupied but its class unknown).
//
// Tie rule (docs/ANNOTATION.md): a voxel's label is the class with the most points in it; among
// classes with equally many points the LOWER class id wins. Unlabelled points only decide when
// the voxel holds no labelled point at all: then the voxel is occupied with the ignore id. Lower
// ids first because hocc's class sets list objects (pedestrian, robot, chair ...) before the large
// surfaces (floor, wall) that they touch, so thin objects are not eaten by their support.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/classset.h"
#include "core/grid.h"

namespace hocc::annotate {

/// Slot of a point label: the label itself for a class id other than free, else the unlabelled
/// slot `classes.num_ids()`.
inline int label_slot(const ClassSet& classes, int label) {
  return (label >= 0 && label < classes.num_ids() && label != classes.free_id) ? label : classes.num_ids();
}

/// The majority label of per-slot counts (size num_ids + 1) with the tie rule above. Returns the
/// free id when every count is 0.
uint8_t majority_label(const ClassSet& classes, const uint32_t* counts);

/// Points downsampled into cubic cells of edge `cell_m`, each keeping the centroid of its points
/// and how many points of each label slot fell into it. The frame of the points is the caller's
/// (world for the static map, box frame for an object). Why own code and not pcl::VoxelGrid:
/// VoxelGrid needs the whole cloud in memory at once (14 M points for a 200-frame clip) and
/// keeps one label per cell; this adds points incrementally, frame by frame, and keeps the
/// label histogram that the majority vote needs.
class CellCloud {
 public:
  CellCloud() = default;
  /// `num_slots` = ClassSet::num_ids() + 1. Cell coordinates must stay within +-2^20 cells of the
  /// origin (+-52 km at 5 cm); add() returns false for a point beyond (it is not added).
  CellCloud(double cell_m, int num_slots);

  /// Adds one point (metres, in this cloud's frame) with its label slot.
  bool add(const Eigen::Vector3d& p_m, int slot);
  /// Adds every cell of `other` (same cell size and slots) with its counts; its centroid is
  /// re-binned here.
  void merge(const CellCloud& other);

  size_t size() const { return sum_.size(); }
  int num_slots() const { return num_slots_; }
  double cell_m() const { return cell_m_; }
  /// Centroid of cell i (metres, the cloud's frame).
  Eigen::Vector3f centroid(size_t i) const { return (sum_[i] / double(n_[i])).cast<float>(); }
  /// Label counts of cell i, num_slots() values.
  const uint32_t* counts(size_t i) const { return &counts_[i * num_slots_]; }
  uint64_t num_points() const { return num_points_; }
  /// Centroids of all cells, in insertion order (computed on each call).
  std::vector<Eigen::Vector3f> centroids() const;

 private:
  double cell_m_ = 0.05;
  int num_slots_ = 0;
  uint64_t num_points_ = 0;
  // Open-addressing hash (linear probing) from packed cell coordinates to the cell index:
  // std::unordered_map costs a node allocation per cell and was the slowest part of accumulation.
  std::vector<uint64_t> keys_;   // kEmpty where unused
  std::vector<uint32_t> slots_;  // cell index per key slot
  std::vector<Eigen::Vector3d> sum_;
  std::vector<uint32_t> n_;
  std::vector<uint32_t> counts_;  // size() * num_slots_
  size_t find_or_insert(uint64_t key);
  void grow();
};

/// Majority-vote voxelizer for one grid. Votes are added as points (count 1 of one slot) or as
/// cells (a slot histogram); finish() writes `semantics` (x-major, free where no vote). Reusable:
/// reset() clears only the voxels touched since the last reset. Not thread-safe; use one per thread.
class VoxelVoter {
 public:
  VoxelVoter(const GridSpec& grid, const ClassSet& classes);
  void reset();
  /// A point in the grid's (ego) frame, metres; ignored outside the grid. Returns true if inside.
  bool add_point(const Eigen::Vector3f& p_ego_m, uint8_t label);
  /// A cell histogram at an ego-frame position (metres); `counts` (num_ids + 1 values) must stay
  /// alive until finish(). Returns true if inside the grid.
  bool add_counts(const Eigen::Vector3f& p_ego_m, const uint32_t* counts);
  /// Writes the labels of all voxels (resized to the grid) and returns the number of occupied ones.
  size_t finish(std::vector<uint8_t>* semantics) const;
  const GridSpec& grid() const { return grid_; }
  /// Flat x-major index of the voxel an ego-frame point (metres) votes in, -1 outside the grid.
  int64_t flat_of(const Eigen::Vector3f& p_ego_m) const;

 private:
  GridSpec grid_;
  const ClassSet* classes_;
  Eigen::Vector3f min_;
  float inv_voxel_;
  std::vector<int32_t> head_;          // per voxel: first vote entry, -1 if none
  std::vector<int32_t> next_;          // per entry: next entry of the same voxel
  std::vector<const uint32_t*> what_;  // per entry: the counts
  std::vector<uint32_t> touched_;      // voxels with at least one entry
  std::vector<uint32_t> unit_;         // identity histograms for add_point: row = slot
  void push(int64_t flat, const uint32_t* counts);
};

/// Convenience: voxelize labelled ego-frame points (metres) into `grid`.
std::vector<uint8_t> voxelize_points(const GridSpec& grid, const ClassSet& classes,
                                     const std::vector<Eigen::Vector3f>& p_ego_m, const std::vector<uint8_t>& labels);

}  // namespace hocc::annotate
