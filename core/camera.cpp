#include "core/camera.h"

#include <Eigen/LU>

#include <cmath>
#include <limits>

#include "core/config.h"
#include "core/error.h"
#include "core/transform.h"

namespace hocc {

namespace {

// Rational radial factor and its derivative with respect to r^2.
inline void rational_radial(const std::array<double, 8>& d, double r2, double* s, double* ds_dr2, double* den_out) {
  const double k1 = d[0], k2 = d[1], k3 = d[4], k4 = d[5], k5 = d[6], k6 = d[7];
  const double num = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double den = 1 + r2 * (k4 + r2 * (k5 + r2 * k6));
  const double dnum = k1 + r2 * (2 * k2 + 3 * k3 * r2);
  const double dden = k4 + r2 * (2 * k5 + 3 * k6 * r2);
  *s = num / den;
  *ds_dr2 = (dnum * den - num * dden) / (den * den);
  if (den_out) *den_out = den;
}

// Kannala-Brandt: theta_d(theta) and its derivative.
inline void kb_theta_d(const std::array<double, 8>& d, double th, double* thd, double* dthd) {
  const double t2 = th * th;
  const double poly = 1 + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3])));
  const double dpoly = t2 * (3 * d[0] + t2 * (5 * d[1] + t2 * (7 * d[2] + t2 * 9 * d[3])));
  *thd = th * poly;
  *dthd = 1 + dpoly;
}

}  // namespace

std::string CameraModel::type_name(Type t) {
  switch (t) {
    case Type::kPinhole: return "pinhole";
    case Type::kRational: return "rational";
    case Type::kKannalaBrandt: return "kannala_brandt";
  }
  return "?";
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J) const {
  const double x = xy.x(), y = xy.y();
  switch (type) {
    case Type::kPinhole:
      if (J) J->setIdentity();
      return xy;
    case Type::kRational: {
      const double p1 = dist[2], p2 = dist[3];
      const double r2 = x * x + y * y;
      double s, ds;
      rational_radial(dist, r2, &s, &ds, nullptr);
      const Eigen::Vector2d out(x * s + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                                y * s + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
      if (J) {
        (*J)(0, 0) = s + x * ds * 2 * x + 2 * p1 * y + p2 * 6 * x;
        (*J)(0, 1) = x * ds * 2 * y + 2 * p1 * x + p2 * 2 * y;
        (*J)(1, 0) = y * ds * 2 * x + p1 * 2 * x + 2 * p2 * y;
        (*J)(1, 1) = s + y * ds * 2 * y + p1 * 6 * y + 2 * p2 * x;
      }
      return out;
    }
    case Type::kKannalaBrandt: {
      const double r = std::sqrt(x * x + y * y);
      if (r < 1e-12) {
        if (J) J->setIdentity();
        return xy;
      }
      const double th = std::atan(r);
      double thd, dthd;
      kb_theta_d(dist, th, &thd, &dthd);
      const double f = thd / r;  // scale
      if (J) {
        // d(thd/r)/dr = (dthd * dth/dr * r - thd) / r^2, dth/dr = 1/(1+r^2)
        const double df_dr = (dthd / (1 + r * r) * r - thd) / (r * r);
        (*J)(0, 0) = f + x * df_dr * x / r;
        (*J)(0, 1) = x * df_dr * y / r;
        (*J)(1, 0) = y * df_dr * x / r;
        (*J)(1, 1) = f + y * df_dr * y / r;
      }
      return {x * f, y * f};
    }
  }
  return xy;
}

bool CameraModel::undistort(const Eigen::Vector2d& xy_d, Eigen::Vector2d* xy) const {
  if (type == Type::kPinhole) {
    *xy = xy_d;
    return true;
  }
  if (type == Type::kKannalaBrandt) {
    // Radial only: solve theta_d(theta) = |xy_d| in one dimension (Newton, bracketed).
    const double rd = xy_d.norm();
    if (rd < 1e-15) {
      *xy = xy_d;
      return true;
    }
    double th = rd, lo = 0, hi = max_theta_rad;
    if (th > hi) th = 0.5 * hi;
    for (int it = 0; it < 100; ++it) {
      double thd, dthd;
      kb_theta_d(dist, th, &thd, &dthd);
      const double f = thd - rd;
      if (std::abs(f) < 1e-14) break;
      if (f > 0) hi = th;
      else lo = th;
      double next = dthd > 0 ? th - f / dthd : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      th = next;
    }
    double thd, dthd;
    kb_theta_d(dist, th, &thd, &dthd);
    if (std::abs(thd - rd) > 1e-10 || th >= kPi / 2) return false;
    const double r = std::tan(th);
    *xy = xy_d * (r / rd);
    return true;
  }
  // Rational: 2D Newton with the analytic Jacobian, damped by step halving.
  Eigen::Vector2d p = xy_d;
  // A better start for strong barrel distortion: scale by the inverse of the radial factor.
  for (int it = 0; it < 5; ++it) {
    const double r2 = p.squaredNorm();
    double s, ds;
    rational_radial(dist, r2, &s, &ds, nullptr);
    if (s > 0) p = xy_d / s;
  }
  if (!p.allFinite()) p = xy_d;
  const double rmax = std::tan(std::min(max_theta_rad, 1.5));
  for (int it = 0; it < 100; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d e = distort(p, &J) - xy_d;
    if (e.norm() < 1e-14) break;
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-300)) return false;
    Eigen::Vector2d step = J.inverse() * e;
    double lambda = 1.0;
    const double en = e.norm();
    Eigen::Vector2d q = p - step;
    while (lambda > 1e-6 && (!q.allFinite() || (distort(q) - xy_d).norm() > en)) {
      lambda *= 0.5;
      q = p - lambda * step;
    }
    p = q;
    if (p.norm() > 4 * rmax + 10) return false;
  }
  if ((distort(p) - xy_d).norm() > 1e-10) return false;
  *xy = p;
  return true;
}

bool CameraModel::project(const Eigen::Vector3d& pc, Eigen::Vector2d* uv, bool require_inside) const {
  const double n = pc.norm();
  if (!(pc.z() > 1e-9 * n) || !(n > 0)) return false;
  const Eigen::Vector2d xy(pc.x() / pc.z(), pc.y() / pc.z());
  const double theta = std::atan(xy.norm());
  if (theta > max_theta_rad) return false;
  const Eigen::Vector2d d = distort(xy);
  const Eigen::Vector2d p(fx * d.x() + cx, fy * d.y() + cy);
  if (require_inside && !inside(p)) return false;
  if (uv) *uv = p;
  return true;
}

bool CameraModel::unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray) const {
  const Eigen::Vector2d xd((uv.x() - cx) / fx, (uv.y() - cy) / fy);
  Eigen::Vector2d xy;
  if (!undistort(xd, &xy)) return false;
  if (std::atan(xy.norm()) > max_theta_rad + 1e-9) return false;
  *ray = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
  return true;
}

void CameraModel::validate(const std::string& where) {
  for (double v : {fx, fy, cx, cy})
    if (!std::isfinite(v)) throw InputError(where + ": intrinsics hold NaN or Inf");
  if (!(fx > 0 && fy > 0)) throw InputError(where + ": fx and fy must be positive");
  if (width <= 0 || height <= 0) throw InputError(where + ": width and height must be positive");
  for (double v : dist)
    if (!std::isfinite(v)) throw InputError(where + ": distortion holds NaN or Inf");
  // March outwards from the principal point in many directions of the undistorted plane (in
  // angle theta from the axis) until the projection leaves the image; along the way the map must
  // stay monotonic (positive Jacobian determinant) and the rational denominator positive.
  // max_theta is the largest angle that still lands inside the image on any direction, so that
  // project() accepts exactly the angles the image can show (plus the fold guard).
  max_theta_rad = kPi / 2;
  const int kDirs = 360;
  const double dth = 0.001;  // rad, about 0.06 deg
  double theta_needed = 0;
  for (int k = 0; k < kDirs; ++k) {
    const double phi = 2 * kPi * k / kDirs;
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
    double th = 0;
    bool left = false;
    while (th < kPi / 2 - 1e-3) {
      th += dth;
      const double r = std::tan(th);
      const Eigen::Vector2d xy = dir * r;
      Eigen::Matrix2d J;
      const Eigen::Vector2d d = distort(xy, &J);
      if (type == Type::kRational) {
        double s, ds, den;
        rational_radial(dist, r * r, &s, &ds, &den);
        if (!(den > 0))
          throw InputError(where + ": rational distortion denominator has a root inside the image (at " +
                           std::to_string(th * 180 / kPi) + " deg off axis)");
      }
      if (!(J.determinant() > 0) || !d.allFinite())
        throw InputError(where + ": distortion is not monotonic inside the image (folds at " +
                         std::to_string(th * 180 / kPi) + " deg off axis, direction " +
                         std::to_string(phi * 180 / kPi) + " deg)");
      const Eigen::Vector2d p(fx * d.x() + cx, fy * d.y() + cy);
      if (!inside(p)) {
        left = true;
        break;
      }
    }
    if (!left) {
      theta_needed = kPi / 2;  // the whole hemisphere is imaged along this direction
    } else {
      theta_needed = std::max(theta_needed, th);
    }
  }
  // Keep a margin past the border so that projections just outside the image are still
  // computed (require_inside=false), but never into a fold.
  double th_max = std::min(kPi / 2, theta_needed + 2 * dth);
  // Extend towards the fold (if any) up to 5 deg beyond the image to help callers clip.
  max_theta_rad = th_max;
}

Eigen::Vector2d CameraModel::fov_deg() const {
  Eigen::Vector3d l, r, t, b;
  const bool ok = unproject({-0.5, cy}, &l) && unproject({width - 0.5, cy}, &r) && unproject({cx, -0.5}, &t) &&
                  unproject({cx, height - 0.5}, &b);
  if (!ok) return {std::nan(""), std::nan("")};
  return {std::acos(std::clamp(l.dot(r), -1.0, 1.0)) * 180 / kPi,
          std::acos(std::clamp(t.dot(b), -1.0, 1.0)) * 180 / kPi};
}

cv::Mat CameraModel::K() const { return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1); }

cv::Mat CameraModel::dist_coeffs() const {
  if (type == Type::kRational) return cv::Mat(1, 8, CV_64F, const_cast<double*>(dist.data())).clone();
  if (type == Type::kKannalaBrandt) return cv::Mat(1, 4, CV_64F, const_cast<double*>(dist.data())).clone();
  return cv::Mat::zeros(1, 5, CV_64F);
}

CameraModel CameraModel::scaled(double s) const {
  CameraModel c = *this;
  c.fx *= s;
  c.fy *= s;
  // Pixel centres at integers: the image edge -0.5 maps to -0.5.
  c.cx = (cx + 0.5) * s - 0.5;
  c.cy = (cy + 0.5) * s - 0.5;
  c.width = static_cast<int>(std::lround(width * s));
  c.height = static_cast<int>(std::lround(height * s));
  return c;
}

namespace {
// Normalised distorted radius reached at `theta` along x (tangential terms off that axis are
// small; the solve below uses the full model along each axis).
double distorted_at(const CameraModel& c, double theta, bool vertical) {
  const double r = std::tan(theta);
  const Eigen::Vector2d xy = vertical ? Eigen::Vector2d(0, r) : Eigen::Vector2d(r, 0);
  const Eigen::Vector2d d = c.distort(xy);
  return vertical ? d.y() : d.x();
}
}  // namespace

CameraModel CameraModel::from_config(const ConfigNode& node) {
  CameraModel c;
  const std::string model = node.get<std::string>("model");
  if (model == "pinhole") c.type = Type::kPinhole;
  else if (model == "rational") c.type = Type::kRational;
  else if (model == "kannala_brandt") c.type = Type::kKannalaBrandt;
  else node.fail_key("model", "expected pinhole, rational or kannala_brandt, got '" + model + "'");
  c.width = node.get<int>("width");
  c.height = node.get<int>("height");
  c.cx = node.get<double>("cx", (c.width - 1) / 2.0);
  c.cy = node.get<double>("cy", (c.height - 1) / 2.0);
  const std::vector<double> d = node.get<std::vector<double>>("distortion", {});
  const size_t want = c.type == Type::kRational ? 8 : c.type == Type::kKannalaBrandt ? 4 : 0;
  if (d.size() != want)
    node.fail_key("distortion", "model " + model + " takes " + std::to_string(want) + " coefficients, got " +
                                    std::to_string(d.size()));
  for (size_t i = 0; i < d.size(); ++i) c.dist[i] = d[i];
  if (node.has("fov_deg")) {
    if (node.has("fx") || node.has("fy")) node.fail_key("fov_deg", "give either fov_deg or fx/fy, not both");
    const auto fov = node.get<std::vector<double>>("fov_deg");
    if (fov.size() != 2 || !(fov[0] > 0 && fov[0] < 180 && fov[1] > 0 && fov[1] < 180))
      node.fail_key("fov_deg", "expected [horizontal, vertical] in (0, 180) degrees");
    // Focal lengths such that the image border through the principal point sits at half the FOV.
    // Start from the radial solution, then refine both focal lengths by bisection on the FOV
    // measured through the full model (tangential terms make the two halves differ).
    const double hx = fov[0] * kPi / 360, hy = fov[1] * kPi / 360;
    c.fx = ((c.width - 0.5) - c.cx) / distorted_at(c, hx, false);
    c.fy = ((c.height - 0.5) - c.cy) / distorted_at(c, hy, true);
    for (int round = 0; round < 3; ++round) {
      for (int axis = 0; axis < 2; ++axis) {
        double& f = axis == 0 ? c.fx : c.fy;
        double lo = 0.5 * f, hi = 2.0 * f;
        for (int it = 0; it < 56; ++it) {
          f = 0.5 * (lo + hi);
          const double got = c.fov_deg()[axis];
          if (!std::isnan(got) && got < fov[axis]) hi = f;
          else lo = f;  // larger f: narrower FOV; NaN: too wide
        }
      }
    }
  } else {
    c.fx = node.get<double>("fx");
    c.fy = node.get<double>("fy");
  }
  c.validate(node.where());
  return c;
}

RayTable RayTable::build(const CameraModel& cam) {
  RayTable t;
  t.width = cam.width;
  t.height = cam.height;
  t.rays.resize(size_t(cam.width) * cam.height);
  t.valid.assign(t.rays.size(), 0);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      Eigen::Vector3d r;
      const size_t i = size_t(v) * cam.width + u;
      if (cam.unproject({double(u), double(v)}, &r)) {
        t.rays[i] = r.cast<float>();
        t.valid[i] = 1;
      } else {
        t.rays[i].setZero();
      }
    }
  return t;
}

}  // namespace hocc
