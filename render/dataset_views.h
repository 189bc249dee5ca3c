// All the views of one dataset frame: occupancy, GT | prediction | error, the six images as a mosaic
// and a panorama, the LiDAR sweep in perspective and bird's eye, LiDAR points in the images.
// Built only when hocc_data exists (HOCC_RENDER_HAS_DATA).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/occupancy.h"
#include "data/dataset.h"
#include "render/panels.h"
#include "render/voxel_renderer.h"

namespace hocc::render {

struct NamedImage {
  std::string name;     ///< file stem: occupancy, comparison, mosaic, panorama, lidar_perspective, ...
  std::string caption;  ///< one line for galleries
  cv::Mat image;        ///< BGR
};

struct FrameViewOptions {
  RenderOptions render;        ///< size of each voxel / LiDAR view
  std::string view = "chase";  ///< camera preset (view_by_name)
  PointColoring lidar_coloring = PointColoring::kClass;
  int tile_width = 480;       ///< mosaic tile width, pixels
  int panorama_height = 240;  ///< panorama strip height, pixels
  bool images = true;         ///< camera mosaic, panorama, LiDAR-in-images (needs the images)
  bool lidar = true;          ///< LiDAR views (needs lidar.pcd)
};

/// Renders the views of DATASET/<clip>/<frame>. Occupancy views need labels.npz (skipped when
/// absent); the comparison panel needs `prediction` (semantics of the dataset's grid), and uses the
/// GT's mask_camera when present. Throws InputError (naming clip, frame and file) on bad data.
std::vector<NamedImage> frame_views(Renderer& renderer, const Dataset& ds, const std::string& clip,
                                    const std::string& frame, const OccupancyFrame* prediction,
                                    const FrameViewOptions& options);

}  // namespace hocc::render
