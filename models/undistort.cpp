#include "models/undistort.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace hocc::models {

CameraModel undistorted_camera(const CameraModel& cam) {
  CameraModel p = cam;
  p.type = CameraModel::Type::kPinhole;
  p.dist.fill(0.0);
  p.max_theta_rad = 1.5707963267948966;
  return p;
}

ImageUndistorter::ImageUndistorter(const CameraModel& cam) : cam_(cam), pinhole_(undistorted_camera(cam)) {
  map_x_.create(cam.height, cam.width, CV_32F);
  map_y_.create(cam.height, cam.width, CV_32F);
  for (int v = 0; v < cam.height; ++v) {
    float* mx = map_x_.ptr<float>(v);
    float* my = map_y_.ptr<float>(v);
    for (int u = 0; u < cam.width; ++u) {
      Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      Eigen::Vector2d uv;
      if (cam_.project(ray, &uv, true)) {
        mx[u] = float(uv.x());
        my[u] = float(uv.y());
      } else {
        mx[u] = my[u] = -1e4f;  // outside: BORDER_CONSTANT gives black
      }
    }
  }
}

cv::Mat ImageUndistorter::apply(const cv::Mat& raw) const {
  if (raw.cols != cam_.width || raw.rows != cam_.height)
    throw InputError("undistort: image is " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                     ", the camera is " + std::to_string(cam_.width) + "x" + std::to_string(cam_.height));
  cv::Mat out;
  cv::remap(raw, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace hocc::models
