#include "render/dataset_views.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace hocc::render {

namespace {
// Depth colour range of LiDAR points drawn into images: the near field a humanoid acts in.
constexpr double kDepthRange_m = 10.0;

const FrameInfo& find_frame(const Dataset& ds, const std::string& clip, const std::string& frame) {
  for (const auto& f : ds.clip(clip).frames)
    if (f.id == frame) return f;
  throw InputError(ds.root().string() + ": clip " + clip + " has no frame '" + frame + "'");
}
}  // namespace

std::vector<NamedImage> frame_views(Renderer& renderer, const Dataset& ds, const std::string& clip,
                                    const std::string& frame, const OccupancyFrame* pred, const FrameViewOptions& opt) {
  std::vector<NamedImage> out;
  const FrameInfo& fi = find_frame(ds, clip, frame);
  const GridSpec& grid = ds.grid();
  const ClassSet& cs = ds.classes();
  const double aspect = double(opt.render.width) / opt.render.height;
  const ViewCamera cam = view_by_name(opt.view, grid, aspect);
  const std::string where = clip + "/" + frame;

  if (ds.has_labels(clip, frame)) {
    const OccupancyFrame gt = ds.read_labels(clip, frame);
    const VoxelPalette pal = VoxelPalette::from_classes(cs);
    out.push_back({"occupancy", where + ": ground-truth occupancy (" + opt.view + " view)",
                   with_title(render_grid(renderer, grid, gt.semantics, pal, cam, opt.render), "ground truth")});
    if (pred) {
      if (pred->semantics.size() != gt.semantics.size())
        throw InputError(where + ": prediction has " + std::to_string(pred->semantics.size()) +
                         " voxels, the ground truth " + std::to_string(gt.semantics.size()));
      ComparisonPanel p = comparison_panel(renderer, grid, cs, gt.semantics, pred->semantics, cam, opt.render,
                                           &gt.mask_camera, &gt.mask_lidar);
      out.push_back({"comparison", where + ": ground truth | prediction; " + p.summary(), p.image});
    }
  } else if (pred) {
    throw InputError(ds.labels_path(clip, frame).string() + ": no ground truth to compare the prediction with");
  }

  const Rig& rig = ds.rig();
  std::vector<Eigen::Vector3f> pts_ego;
  std::vector<Rgb> pts_rgb;
  if (opt.lidar) {
    const LidarSweep sweep = ds.read_lidar(clip, frame);
    pts_ego = lidar_to_ego(sweep.xyz_m, rig.lidar.T_ego_from_lidar, fi.T_ego_from_rig);
    pts_rgb =
        color_points(pts_ego, sweep.label, sweep.intensity, opt.lidar_coloring, cs, grid.min_m.z(), grid.max_m.z());
    PointLayer layer{pts_ego, pts_rgb, 2.0f};
    RenderScene s;
    s.grid = &grid;
    s.points = &layer;
    RenderOptions ro = opt.render;
    ro.edges = false;
    const char* mode = opt.lidar_coloring == PointColoring::kClass    ? "class"
                       : opt.lidar_coloring == PointColoring::kHeight ? "height"
                                                                      : "intensity";
    out.push_back({"lidar_perspective",
                   where + ": LiDAR sweep (" + std::to_string(sweep.size()) + " points) coloured by " + mode,
                   with_title(renderer.render(s, ViewCamera::orbit(grid, 200, 35), ro), "LiDAR, perspective")});
    out.push_back({"lidar_bev", where + ": LiDAR sweep, bird's eye, coloured by " + mode,
                   with_title(renderer.render(s, ViewCamera::birds_eye(grid, aspect), ro), "LiDAR, bird's eye")});
  }

  if (opt.images && !rig.cameras.empty()) {
    std::vector<cv::Mat> imgs;
    std::vector<std::string> names;
    for (const auto& c : rig.cameras) {
      imgs.push_back(ds.read_image(clip, frame, c.name));
      names.push_back(c.name);
    }
    out.push_back({"mosaic", where + ": the " + std::to_string(imgs.size()) + " camera images in rig order",
                   camera_mosaic(imgs, names, opt.tile_width)});
    out.push_back({"panorama", where + ": panoramic strip, left to right from the robot's left-rear",
                   panorama_strip(imgs, rig.cameras, opt.panorama_height)});
    if (opt.lidar) {
      std::vector<cv::Mat> proj;
      size_t total = 0;
      for (size_t n = 0; n < imgs.size(); ++n) {
        cv::Mat im = imgs[n].clone();
        total += draw_points_in_image(im, rig.cameras[n].model, rig.cameras[n].T_ego_from_cam, fi.T_ego_from_rig,
                                      pts_ego, nullptr, kDepthRange_m, std::max(1, im.cols / 480));
        proj.push_back(im);
      }
      out.push_back({"lidar_in_images",
                     where + ": LiDAR points projected through the distorted camera models (" + std::to_string(total) +
                         " projections, coloured by depth 0-10 m)",
                     camera_mosaic(proj, names, opt.tile_width)});
    }
  }
  return out;
}

}  // namespace hocc::render
