// Off-screen rendering of voxel grids, point clouds and markers with OSMesa (no display, no X).
//
// An OpenGL 4.5 core-profile context on Mesa's llvmpipe (software, multi-threaded) draws into a
// memory buffer; the result comes back as an OpenCV BGR image. Only the exposed faces of a voxel
// grid are drawn (a face between two drawn voxels is never visible), which keeps a 200x200x24
// grid to a few hundred thousand quads.
//
// Frames: everything is given in the ego frame (x forward, y left, z up, metres; core/transform.h),
// the frame of the occupancy grid (core/grid.h). Image pixels: u to the right, v down, the centre of
// the top-left pixel at (0, 0), as in core/camera.h.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/classset.h"
#include "core/grid.h"

namespace hocc::render {

using Rgb = std::array<uint8_t, 3>;  ///< sRGB, red first

/// Colour and visibility of each of the 256 label ids.
struct VoxelPalette {
  std::array<Rgb, 256> color{};
  std::array<bool, 256> drawn{};
  /// The class set's colours; its free id and ignore id are not drawn. Ids the class set does not
  /// know are drawn magenta so that bad labels are seen rather than hidden.
  static VoxelPalette from_classes(const ClassSet& classes);
};

/// A virtual camera looking at the ego frame (OpenGL conventions inside; see project()).
struct ViewCamera {
  Eigen::Vector3d eye_m{-10, 0, 8};   ///< camera position, ego frame, metres
  Eigen::Vector3d target_m{0, 0, 0};  ///< point looked at, ego frame, metres
  Eigen::Vector3d up{0, 0, 1};        ///< direction that points up in the image, ego frame
  bool orthographic = false;
  double fov_y_deg = 50;               ///< vertical field of view (perspective)
  double ortho_height_m = 20;          ///< height of the view (orthographic), metres
  double near_m = 0.05, far_m = 1000;  ///< clipping distances along the view axis, metres

  /// World-to-eye (view) matrix and projection matrix for an image of aspect width / height.
  Eigen::Matrix4d view_matrix() const;
  Eigen::Matrix4d projection_matrix(double aspect) const;
  /// Pixel (u right, v down; top-left pixel centre at (0, 0)) where an ego-frame point lands in an
  /// image of width x height; nullopt when it is behind the camera or outside the clip volume.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_ego_m, int width, int height) const;

  /// Orthographic, straight down on the grid; forward (+x) points up in the image, the robot's
  /// left (+y) to the left. The whole grid fits an image of the given aspect with a 4 % margin.
  static ViewCamera birds_eye(const GridSpec& grid, double aspect);
  /// Perspective, behind and above the ego (which sits at the ego origin) looking forward and down.
  static ViewCamera chase(const GridSpec& grid);
  /// Perspective, around the grid centre: azimuth from +x towards +y, elevation above the xy plane,
  /// both degrees; the distance fits the grid's diagonal in view.
  static ViewCamera orbit(const GridSpec& grid, double azimuth_deg, double elevation_deg = 35);
};

/// A preset by name: "bev" (or "birds_eye"), "chase", "orbit" (azimuth 35 deg) or "orbit:<azimuth deg>".
/// Throws InputError for other names.
ViewCamera view_by_name(const std::string& name, const GridSpec& grid, double aspect);

/// Points with one colour each (LiDAR sweeps, markers).
struct PointLayer {
  std::vector<Eigen::Vector3f> xyz_ego_m;  ///< ego frame, metres
  std::vector<Rgb> rgb;                    ///< same length as xyz_ego_m
  float size_px = 2.0f;                    ///< square point size, pixels
};

struct RenderOptions {
  int width = 1280, height = 720;  ///< output size, pixels
  bool lighting = true;            ///< fixed per-face shading (top 1.0, x sides 0.82, y sides 0.68, bottom 0.5);
                                   ///< off: every face shows the exact palette colour
  bool edges = true;               ///< darken a 1-pixel rim on each voxel face
  bool draw_bounds = true;         ///< the grid's bounding box as lines
  bool draw_ego = true;            ///< an arrow at the ego origin pointing forward (+x), with a pole to the floor
  int msaa_samples = 4;            ///< multisample anti-aliasing (0 or 1 = off; exact colours need off)
  Rgb background{255, 255, 255};
};

/// What one render draws: an optional voxel grid, optional points.
struct RenderScene {
  const GridSpec* grid = nullptr;         ///< grid of `labels` (and of the bounds / ego marker)
  const uint8_t* labels = nullptr;        ///< grid->num_voxels() ids, x-major (core/grid.h); may be null
  const VoxelPalette* palette = nullptr;  ///< required when labels are given
  const PointLayer* points = nullptr;
};

/// Triangle mesh of the exposed faces of a grid (interleaved vertices; see voxel_renderer.cpp).
/// Coplanar exposed faces of one class are merged into rectangles (greedy meshing), which cuts
/// floors and walls to a few quads; each vertex carries its position on the rectangle in voxel
/// units so that the shader still outlines every voxel face.
struct VoxelMesh {
  struct Vertex {
    float x, y, z;           ///< ego frame, metres
    uint8_t r, g, b, a;      ///< colour
    int8_t nx, ny, nz, lit;  ///< face normal (unit, *127); lit = 0 for unshaded geometry
    uint16_t u, v;           ///< position on the rectangle, voxels (edges where u or v is whole)
  };
  std::vector<Vertex> vertices;   ///< 4 per quad
  std::vector<uint32_t> indices;  ///< 6 per quad (two triangles)
  size_t voxel_faces = 0;         ///< exposed voxel faces the quads cover
  size_t num_quads() const { return vertices.size() / 4; }
};

/// Builds the exposed faces of every drawn voxel of `labels` (grid.num_voxels() ids, x-major). A
/// face is exposed when the neighbour across it is outside the grid or not drawn. `merge` = greedy
/// merging of coplanar same-class faces (off: one quad per voxel face).
VoxelMesh build_voxel_mesh(const GridSpec& grid, const uint8_t* labels, const VoxelPalette& palette, bool merge = true);

/// An OSMesa context with the shaders of the voxel view. One renderer per thread: render() makes
/// its context current on the calling thread. Throws std::runtime_error when OSMesa cannot
/// create a 4.5 core context.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws `scene` through `camera`; returns a BGR 8-bit image of options.width x options.height.
  cv::Mat render(const RenderScene& scene, const ViewCamera& camera, const RenderOptions& options);
  /// GL_RENDERER and GL_VERSION strings of the context (e.g. "llvmpipe ...", "4.5 (Core Profile) ...").
  std::string gl_info() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: renders a labelled grid with a fresh renderer-local state (the renderer is reused).
cv::Mat render_grid(Renderer& renderer, const GridSpec& grid, const std::vector<uint8_t>& labels,
                    const VoxelPalette& palette, const ViewCamera& camera, const RenderOptions& options);

}  // namespace hocc::render
