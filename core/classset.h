// A set of semantic classes: names, ids, the free and ignore ids, the classes that enter the mean
// of a metric, and display colours.
//
// hocc's own sets (home, industrial, outdoor) use id 0 = free and 1.. for the report's classes;
// Occ3D uses the opposite convention (free = 17, the last id). Nothing in hocc hard-codes either:
// metrics, losses and renderers read free_id / ignore_id / evaluated from here.
// Loaded from configs/classes/<name>.yaml:
//   name: home
//   free_id: 0
//   ignore_id: 255
//   classes:                       # every id that may appear in a label array except ignore
//     - {id: 0, name: free, color: [0, 0, 0]}
//     - {id: 1, name: pedestrian, color: [255, 30, 30]}
//   evaluated: [1, 2, ..., 12]     # ids averaged into mIoU / rayIoU (default: all but free)
//   dynamic: [1, 2]                # classes that move (annotation: boxes), optional
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hocc {

class ConfigNode;

/// Point label of a LiDAR return that hit the robot's own body (data/sim/ego_body.h): not a
/// class and not a scene point; readers drop such points (docs/FORMAT.md). Reserved in every
/// class set: no class id and no ignore id may be 254.
constexpr uint8_t kEgoBodyLabel = 254;

struct ClassInfo {
  uint8_t id = 0;
  std::string name;
  std::array<uint8_t, 3> color{128, 128, 128};  ///< sRGB display colour
};

struct ClassSet {
  std::string name;
  std::vector<ClassInfo> classes;  ///< sorted by id; ids are 0..num_ids()-1 without gaps
  uint8_t free_id = 0;
  uint8_t ignore_id = 255;
  std::vector<uint8_t> evaluated;  ///< ids that enter the mean
  std::vector<uint8_t> dynamic;    ///< ids of classes that move

  /// Number of label ids (including free), i.e. the size of the confusion matrix.
  int num_ids() const { return static_cast<int>(classes.size()); }
  const std::string& name_of(int id) const;
  /// Id of a class by name; throws InputError when unknown.
  uint8_t id_of(const std::string& name) const;
  bool is_dynamic(int id) const;
  bool is_evaluated(int id) const;

  static ClassSet from_config(const ConfigNode& node);
  static ClassSet load(const std::filesystem::path& yaml_path);
  /// Loads configs/classes/<name>.yaml from the source tree (or HOCC_CONFIG_DIR when set).
  static ClassSet builtin(const std::string& name);
};

/// The folder that holds hocc's configs: $HOCC_CONFIG_DIR if set, else <source>/configs.
std::filesystem::path config_dir();

}  // namespace hocc
