// Sensor coverage of a rig on the humanoid's body (hocc rig-coverage, docs/RIG.md): what the
// cameras and the LiDAR can see of the occupancy grid and of the floor around the feet, what the
// robot's own body hides from them, and how far neighbouring cameras overlap. Geometry only: the
// surrounding world (a flat floor, or a frame of a simulated scene) and the body block lines of
// sight; appearance, noise and dropouts play no part.
//
// Frame: the ego frame of a level head (x forward, y left, z up, origin at the head; metres), in
// which the rig's extrinsics (core/rig.h), the body (data/sim/ego_body.h) and the grid
// (core/grid.h) are given. The floor lies at z = CoverageWorld::floor_z_m.
//
// Definitions (docs/RIG.md):
//   a voxel is seen by a camera when its centre projects into the image and the first surface on
//     the line of sight from the camera centre lies no nearer than the centre minus half the
//     voxel's diagonal (a surface voxel is seen);
//   a voxel is seen by the LiDAR when a beam of one sweep (every ring at every azimuth step, from
//     the blind zone on) passes through it before its first surface, that surface's voxel included;
//   a floor cell is a grid column (voxel_m square) around the feet; a camera sees it when it sees
//     the floor point at its centre (within 2 cm), the LiDAR when a beam returns from the floor in it.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/rig.h"
#include "data/sim/ego_body.h"
#include "data/sim/scene.h"

namespace hocc::sim {
struct DataConfig;
}

namespace hocc::rig {

/// What surrounds the robot, in the ego frame.
struct CoverageWorld {
  std::string name;          ///< "flat floor", or the config and frame it came from
  sim::Mesh mesh;            ///< ego frame, metres: static and dynamic geometry posed at the frame
  double floor_z_m = -1.45;  ///< the floor's height in the ego frame, metres
  /// A floor 100 m square at z = -head_height_m (metres below the head) and nothing else.
  static CoverageWorld flat_floor(double head_height_m);
  /// Frame `frame` of clip `clip` of a simulated data config: its scene in that frame's ego frame
  /// (level: the head's sway is left out, as the rig's extrinsics are given for a level head).
  static CoverageWorld from_scene(const sim::DataConfig& config, int clip, int frame);
};

/// The body's shape and the head's height above the floor: `--body BODY.yaml` (docs/RIG.md).
struct BodySpec {
  std::string name = "humanoid";
  double head_height_m = 1.45;  ///< ego origin above the floor, metres
  sim::EgoBodyParams shape;     ///< `enabled`, `carry_box` and `reach` are set by each pose
  /// Reads {name, head_height_m, shape: {ego_body keys}}; InputError names file and key.
  static BodySpec load(const std::string& path);
};

/// One pose of the body, or no body at all (the sensors alone).
struct BodyPose {
  std::string name;                        ///< "none", "walk", "carry", "reach"
  std::optional<sim::EgoBodyParams> body;  ///< nullopt: no body
  double arm_swing = 0;                    ///< in [-1, 1] (sim::ego_body_mesh)
};
/// none; walk (arms at full swing, the left forward); carry (a box held in front); reach (arms
/// forward over a table) of one body shape.
std::vector<BodyPose> standard_poses(const sim::EgoBodyParams& shape);
/// The standard poses named in `names` (in that order); InputError naming an unknown one.
std::vector<BodyPose> select_poses(const sim::EgoBodyParams& shape, const std::vector<std::string>& names);

struct CoverageOptions {
  GridSpec grid = GridSpec::humanoid();
  std::vector<double> floor_radii_m{0.5, 1.0, 2.0};  ///< horizontal discs around the point below the head
  double map_half_m = 4.0;                           ///< floor maps span +- this around it (>= the radii)
  int pixel_width = 240;  ///< per-pixel figures on the cameras scaled to this width (native if smaller)
  int threads = 0;        ///< 0 = default_threads()
};

/// Floor cells within `radius_m` and the shares of them seen, each in [0, 1].
struct FloorDisc {
  double radius_m = 0;
  double camera = 0, lidar = 0, both = 0, either = 0;
  double lost_camera = 0;  ///< seen by a camera without the body, by none with it
};

struct CameraCoverage {
  std::string name;
  double grid = 0;         ///< share of the grid's voxels it sees
  double floor = 0;        ///< share of the floor cells within the largest radius it sees
  double body_pixels = 0;  ///< share of its image whose first surface is the robot's body
  double floor_min_m = std::numeric_limits<double>::quiet_NaN();  ///< nearest floor point it sees, horizontal m
};

/// Figures of one rig in one pose; shares in [0, 1].
struct PoseCoverage {
  std::string pose;
  double grid_camera = 0, grid_camera2 = 0;          ///< voxels seen by >= 1 / >= 2 cameras
  double grid_lidar = 0, grid_both = 0;              ///< ... by the LiDAR, by both a camera and the LiDAR
  double grid_lost_camera = 0, grid_lost_lidar = 0;  ///< seen without the body, not with it
  std::vector<FloorDisc> floor;                      ///< one per CoverageOptions::floor_radii_m
  double camera_floor_min_m = std::numeric_limits<double>::quiet_NaN();  ///< nearest floor point a camera sees
  double lidar_floor_min_m = std::numeric_limits<double>::quiet_NaN();   ///< nearest floor return, horizontal
  double lidar_beams_on_body = 0;  ///< share of the sweep's beams whose first surface is the body
  std::vector<CameraCoverage> cameras;
  double seconds = 0;  ///< wall time of this pose's measurement

  // Maps (for the images). Voxels in the grid's flat order; floor cells row-major over the map,
  // row r at x = map_half - (r + 0.5) * voxel (forward at the top), column c at
  // y = map_half - (c + 0.5) * voxel (left at the left).
  std::vector<uint8_t> voxel_cameras;       ///< cameras that see each voxel
  std::vector<uint8_t> voxel_lidar;         ///< 1: the LiDAR sees it
  int map_cells = 0;                        ///< the floor map is map_cells x map_cells
  std::vector<uint32_t> floor_camera_bits;  ///< bit c: camera c sees the cell
  std::vector<uint8_t> floor_lidar;         ///< 1: a floor return in the cell
  std::vector<uint8_t> floor_body;          ///< 1: the body is above the cell (its footprint)
};

/// Overlap of two angularly neighbouring cameras, a and b (at infinity: directions only).
struct CameraOverlap {
  std::string a, b;
  double horizon_deg = 0;  ///< azimuth range, at elevation 0 in the ego frame, that both image
  double share_a = 0;      ///< share of a's image (pixels) whose directions b also images
  int center_row_px = 0;   ///< pixels of a's centre row (native size) that b also images
};

struct RigCoverage {
  std::string rig;
  std::string world;
  std::vector<PoseCoverage> poses;  ///< "none" (always measured: the reference of the lost shares) first
  std::vector<CameraOverlap> overlaps;
};

/// Measures `rig` without a body ("none", first) and in each pose with one (a "none" among
/// `poses` is not measured twice). Deterministic.
RigCoverage measure_rig_coverage(const Rig& rig, const std::vector<BodyPose>& poses, const CoverageWorld& world,
                                 const CoverageOptions& options);

/// Overlaps of the cameras ordered by the azimuth of their optical axes, neighbours cyclically
/// (one pair for 2 cameras, none for fewer). `pixel_width`: the share of each image is counted on
/// the camera scaled to this width (native if smaller), as CoverageOptions::pixel_width.
std::vector<CameraOverlap> camera_overlaps(const Rig& rig, int pixel_width = 240);

}  // namespace hocc::rig
