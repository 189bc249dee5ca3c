// The readers of user files that are fuzzed, each called as hocc's commands call it: the in-process
// mutation harness (tests/robustness/test_fuzz.cpp) and the libFuzzer targets (tests/fuzz/) share
// them. Each throws an InputError naming the file (a dataset: its root) on bad input; anything
// else it throws, or a crash, is a bug.
#pragma once

#include <filesystem>
#include <optional>

#include "core/occupancy.h"
#include "data/dataset.h"
#include "data/sim/simulator.h"
#include "render/report_manifest.h"

namespace hocc::test::readers {

/// A labels.npz as `hocc eval` and the training loader read it.
inline void labels_npz(const std::filesystem::path& f) { read_occupancy(f, std::nullopt, false); }

/// A lidar.pcd (the header check, then PCL's reader).
inline void lidar_pcd(const std::filesystem::path& f) { read_pcd(f); }

/// A data config of `hocc simulate` (YAML through the strict config reader).
inline void data_config(const std::filesystem::path& f) { sim::DataConfig::load(f); }

/// A dataset opened as `hocc info` does: dataset.yaml, then every clip's clip.json.
inline void dataset(const std::filesystem::path& root) {
  const Dataset ds = Dataset::open(root);
  for (const auto& c : ds.meta().clips) ds.clip(c);
}

/// One clip's clip.json, as Dataset::open reads each (without the rig's checks, which cost most of
/// an open).
inline void clip_json(const std::filesystem::path& f) { Dataset::read_clip(f, f.parent_path().filename().string()); }

/// A report manifest, every result it names parsed (`hocc report`).
inline void report_manifest(const std::filesystem::path& f) { render::report::read_manifest(f); }

}  // namespace hocc::test::readers
