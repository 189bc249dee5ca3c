// Free-space map, A* planner, the humanoid's walk and its odometry.
#include "data/sim/walk.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <queue>

#include "core/config.h"
#include "core/error.h"

namespace hocc::sim {

namespace {
double wrap(double a) { return std::remainder(a, 2 * kPi); }
}  // namespace

// ---------------------------------------------------------------- FreeMap

FreeMap FreeMap::build(const Scene& scene, double cell, double z_lo, double z_hi) {
  FreeMap m;
  m.cell_m = cell;
  m.origin_m = scene.bounds_lo;
  m.nx = std::max(1, static_cast<int>(std::ceil((scene.bounds_hi.x() - scene.bounds_lo.x()) / cell)));
  m.ny = std::max(1, static_cast<int>(std::ceil((scene.bounds_hi.y() - scene.bounds_lo.y()) / cell)));
  m.blocked.assign(size_t(m.nx) * m.ny, 0);
  auto mark = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - m.origin_m.x()) / cell)));
    const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - m.origin_m.y()) / cell)));
    const int x1 = std::min(m.nx - 1, static_cast<int>(std::floor((hi.x() - m.origin_m.x()) / cell)));
    const int y1 = std::min(m.ny - 1, static_cast<int>(std::floor((hi.y() - m.origin_m.y()) / cell)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) m.blocked[size_t(y) * m.nx + x] = 1;
  };
  const Mesh& mesh = scene.static_mesh;
  for (const auto& tri : mesh.triangles) {
    Eigen::AlignedBox3f bb(mesh.vertices[tri[0]]);
    bb.extend(mesh.vertices[tri[1]]);
    bb.extend(mesh.vertices[tri[2]]);
    if (bb.max().z() < z_lo || bb.min().z() > z_hi) continue;
    mark(bb.min().head<2>().cast<double>(), bb.max().head<2>().cast<double>());
  }
  for (const auto& f : scene.no_walk) mark(f.lo, f.hi);
  // The border of the map is never free (walkers stay inside the scene bounds).
  for (int x = 0; x < m.nx; ++x) m.blocked[x] = m.blocked[size_t(m.ny - 1) * m.nx + x] = 1;
  for (int y = 0; y < m.ny; ++y) m.blocked[size_t(y) * m.nx] = m.blocked[size_t(y) * m.nx + m.nx - 1] = 1;
  return m;
}

FreeMap FreeMap::inflated(double radius) const {
  FreeMap o = *this;
  const int r = static_cast<int>(std::ceil(radius / cell_m));
  // Separable approximation is not exact for discs; a disc stencil on ~100k cells is cheap enough.
  std::vector<Eigen::Vector2i> st;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if ((dx * dx + dy * dy) * cell_m * cell_m <= (radius + 0.5 * cell_m) * (radius + 0.5 * cell_m))
        st.emplace_back(dx, dy);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      if (!blocked[size_t(y) * nx + x]) continue;
      // Only cells on the boundary of a blocked region spread.
      bool edge = false;
      for (int k = 0; k < 4 && !edge; ++k) {
        const int xx = x + (k == 0) - (k == 1), yy = y + (k == 2) - (k == 3);
        edge = xx >= 0 && yy >= 0 && xx < nx && yy < ny && !blocked[size_t(yy) * nx + xx];
      }
      if (!edge) continue;
      for (const auto& d : st) {
        const int xx = x + d.x(), yy = y + d.y();
        if (xx >= 0 && yy >= 0 && xx < nx && yy < ny) o.blocked[size_t(yy) * nx + xx] = 1;
      }
    }
  return o;
}

Eigen::Vector2i FreeMap::cell_of(const Eigen::Vector2d& xy) const {
  return {static_cast<int>(std::floor((xy.x() - origin_m.x()) / cell_m)),
          static_cast<int>(std::floor((xy.y() - origin_m.y()) / cell_m))};
}
Eigen::Vector2d FreeMap::centre(int ix, int iy) const {
  return origin_m + Eigen::Vector2d(ix + 0.5, iy + 0.5) * cell_m;
}
bool FreeMap::free(const Eigen::Vector2d& xy) const {
  const auto c = cell_of(xy);
  return cell_free(c.x(), c.y());
}
bool FreeMap::segment_free(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.25 * cell_m))));
  for (int i = 0; i <= n; ++i)
    if (!free(a + (b - a) * (double(i) / n))) return false;
  return true;
}

std::optional<std::vector<Eigen::Vector2d>> FreeMap::plan(const Eigen::Vector2d& from,
                                                          const Eigen::Vector2d& to) const {
  const auto s = cell_of(from), g = cell_of(to);
  if (!cell_free(s.x(), s.y()) || !cell_free(g.x(), g.y())) return std::nullopt;
  const size_t N = size_t(nx) * ny;
  std::vector<float> cost(N, std::numeric_limits<float>::infinity());
  std::vector<int32_t> parent(N, -1);
  using QE = std::pair<float, int32_t>;
  std::priority_queue<QE, std::vector<QE>, std::greater<QE>> q;
  const int32_t si = s.y() * nx + s.x(), gi = g.y() * nx + g.x();
  auto h = [&](int32_t i) { return float(std::hypot(i % nx - g.x(), i / nx - g.y())); };
  cost[si] = 0;
  q.emplace(h(si), si);
  static const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!q.empty()) {
    const auto [f, i] = q.top();
    q.pop();
    if (i == gi) break;
    if (f - h(i) > cost[i] + 1e-4f) continue;
    const int x = i % nx, y = i / nx;
    for (int k = 0; k < 8; ++k) {
      const int xx = x + dx[k], yy = y + dy[k];
      if (!cell_free(xx, yy)) continue;
      if (k >= 4 && (!cell_free(x + dx[k], y) || !cell_free(x, y + dy[k]))) continue;  // no corner cutting
      const int32_t j = yy * nx + xx;
      const float c = cost[i] + (k < 4 ? 1.0f : 1.41421356f);
      if (c < cost[j]) {
        cost[j] = c;
        parent[j] = i;
        q.emplace(c + h(j), j);
      }
    }
  }
  if (parent[gi] < 0 && gi != si) return std::nullopt;
  std::vector<Eigen::Vector2d> cells;
  for (int32_t i = gi; i >= 0; i = parent[i]) {
    cells.push_back(centre(i % nx, i / nx));
    if (i == si) break;
  }
  std::reverse(cells.begin(), cells.end());
  cells.front() = from;
  cells.back() = to;
  // Line-of-sight shortcutting: keep the farthest visible point each time.
  std::vector<Eigen::Vector2d> out{cells.front()};
  size_t i = 0;
  while (i + 1 < cells.size()) {
    size_t j = cells.size() - 1;
    while (j > i + 1 && !segment_free(cells[i], cells[j])) --j;
    out.push_back(cells[j]);
    i = j;
  }
  return out;
}

std::optional<Eigen::Vector2d> FreeMap::nearest_free(const Eigen::Vector2d& xy, double radius) const {
  if (free(xy)) return xy;
  const auto c = cell_of(xy);
  const int r = static_cast<int>(std::ceil(radius / cell_m));
  std::optional<Eigen::Vector2d> best;
  double bd = 1e18;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (!cell_free(c.x() + dx, c.y() + dy)) continue;
      const Eigen::Vector2d q = centre(c.x() + dx, c.y() + dy);
      const double d = (q - xy).squaredNorm();
      if (d < bd && d <= radius * radius) {
        bd = d;
        best = q;
      }
    }
  return best;
}

std::vector<uint8_t> FreeMap::reachable(const Eigen::Vector2d& xy) const {
  std::vector<uint8_t> m(size_t(nx) * ny, 0);
  const auto s = cell_of(xy);
  if (!cell_free(s.x(), s.y())) return {};
  std::deque<int32_t> q{s.y() * nx + s.x()};
  m[q.front()] = 1;
  while (!q.empty()) {
    const int32_t i = q.front();
    q.pop_front();
    const int x = i % nx, y = i / nx;
    for (int k = 0; k < 4; ++k) {
      const int xx = x + (k == 0) - (k == 1), yy = y + (k == 2) - (k == 3);
      if (!cell_free(xx, yy)) continue;
      const int32_t j = yy * nx + xx;
      if (!m[j]) {
        m[j] = 1;
        q.push_back(j);
      }
    }
  }
  return m;
}

std::optional<Eigen::Vector2d> FreeMap::random_free(std::mt19937_64& rng, const std::vector<uint8_t>* mask) const {
  std::vector<int32_t> cand;
  for (int32_t i = 0; i < nx * ny; ++i)
    if (!blocked[i] && (!mask || mask->empty() || (*mask)[i])) cand.push_back(i);
  if (cand.empty()) return std::nullopt;
  const int32_t i = cand[std::uniform_int_distribution<size_t>(0, cand.size() - 1)(rng)];
  return centre(i % nx, i / nx);
}

std::optional<Eigen::Vector2d> FreeMap::largest_region_point() const {
  std::vector<int32_t> label(size_t(nx) * ny, -1);
  int best = -1;
  size_t best_n = 0;
  int32_t best_cell = -1;
  int lab = 0;
  for (int32_t s = 0; s < nx * ny; ++s) {
    if (blocked[s] || label[s] >= 0) continue;
    std::deque<int32_t> q{s};
    label[s] = lab;
    size_t n = 0;
    while (!q.empty()) {
      const int32_t i = q.front();
      q.pop_front();
      ++n;
      const int x = i % nx, y = i / nx;
      for (int k = 0; k < 4; ++k) {
        const int xx = x + (k == 0) - (k == 1), yy = y + (k == 2) - (k == 3);
        if (!cell_free(xx, yy)) continue;
        const int32_t j = yy * nx + xx;
        if (label[j] < 0) {
          label[j] = lab;
          q.push_back(j);
        }
      }
    }
    if (n > best_n) {
      best_n = n;
      best = lab;
      best_cell = s;
    }
    ++lab;
  }
  if (best < 0) return std::nullopt;
  return centre(best_cell % nx, best_cell / nx);
}

// ---------------------------------------------------------------- params

WalkParams WalkParams::from_config(const ConfigNode& n) {
  WalkParams p;
  p.max_speed_mps = n.get<double>("max_speed_mps", p.max_speed_mps);
  p.max_turn_rate_radps = n.get<double>("max_turn_rate_radps", p.max_turn_rate_radps);
  p.head_height_m = n.get<double>("head_height_m", p.head_height_m);
  p.bob_m = n.get<double>("bob_m", p.bob_m);
  p.pitch_sway_deg = n.get<double>("pitch_sway_deg", p.pitch_sway_deg);
  p.roll_sway_deg = n.get<double>("roll_sway_deg", p.roll_sway_deg);
  p.clearance_m = n.get<double>("clearance_m", p.clearance_m);
  p.step_hz = n.get<double>("step_hz", p.step_hz);
  p.pause_prob = n.get<double>("pause_prob", p.pause_prob);
  n.finish();
  if (!(p.max_speed_mps > 0 && p.max_speed_mps <= 3)) n.fail_key("max_speed_mps", "expected a speed in (0, 3] m/s");
  if (!(p.max_turn_rate_radps > 0 && p.max_turn_rate_radps <= 3))
    n.fail_key("max_turn_rate_radps", "expected a turn rate in (0, 3] rad/s");
  if (!(p.head_height_m > 0.3 && p.head_height_m < 3)) n.fail_key("head_height_m", "expected a height in (0.3, 3) m");
  if (!(p.bob_m >= 0 && p.bob_m < 0.2)) n.fail_key("bob_m", "expected an amplitude in [0, 0.2) m");
  if (!(p.pitch_sway_deg >= 0 && p.pitch_sway_deg < 20)) n.fail_key("pitch_sway_deg", "expected [0, 20) degrees");
  if (!(p.roll_sway_deg >= 0 && p.roll_sway_deg < 20)) n.fail_key("roll_sway_deg", "expected [0, 20) degrees");
  if (!(p.clearance_m >= 0.2 && p.clearance_m < 2)) n.fail_key("clearance_m", "expected [0.2, 2) m");
  if (!(p.step_hz > 0 && p.step_hz < 5)) n.fail_key("step_hz", "expected (0, 5) Hz");
  if (!(p.pause_prob >= 0 && p.pause_prob <= 1)) n.fail_key("pause_prob", "expected a probability in [0, 1]");
  return p;
}

OdometryParams OdometryParams::from_config(const ConfigNode& n) {
  OdometryParams p;
  auto rd = [&](const char* k, double& v) {
    v = n.get<double>(k, v);
    if (!(v >= 0 && v < 1)) n.fail_key(k, "expected a non-negative value below 1");
  };
  rd("scale_sigma", p.scale_sigma);
  rd("yaw_bias_sigma_radpm", p.yaw_bias_sigma_radpm);
  rd("trans_noise_m_per_sqrt_m", p.trans_noise_m_per_sqrt_m);
  rd("yaw_noise_rad_per_sqrt_m", p.yaw_noise_rad_per_sqrt_m);
  rd("z_noise_m_per_sqrt_m", p.z_noise_m_per_sqrt_m);
  rd("tilt_noise_rad", p.tilt_noise_rad);
  // One factor on every error above: the pose-error study of the frames ablation (0 = exact).
  const double k = n.get<double>("noise_scale", 1.0);
  if (!(k >= 0 && k <= 10)) n.fail_key("noise_scale", "expected a factor in [0, 10]");
  for (double* v : {&p.scale_sigma, &p.yaw_bias_sigma_radpm, &p.trans_noise_m_per_sqrt_m, &p.yaw_noise_rad_per_sqrt_m,
                    &p.z_noise_m_per_sqrt_m, &p.tilt_noise_rad})
    *v *= k;
  n.finish();
  return p;
}

// ---------------------------------------------------------------- Walk

Walk Walk::simulate(const FreeMap& raw, const WalkParams& P, double duration, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  // Paths are planned with the full clearance; the motion itself only has to keep a slightly
  // smaller one, so that cutting a corner of the planned path does not stop the walker.
  const FreeMap map = raw.inflated(P.clearance_m);
  const FreeMap safety = raw.inflated(P.clearance_m - 0.1);
  const auto start = map.largest_region_point();
  if (!start) throw InputError("scene: no free floor space for the walker (check scene size and clearance)");
  const std::vector<uint8_t> region = map.reachable(*start);
  Eigen::Vector2d p = *map.random_free(rng, &region);
  double yaw = 2 * kPi * U(rng) - kPi, v = 0, w = 0;
  std::vector<Eigen::Vector2d> path;
  size_t seg = 0;
  double pause_left = 0, stuck = 0, step_phase = U(rng);
  // Slow random components of the head sway (sum of sines with seeded phases).
  double ph[6];
  for (double& x : ph) x = 2 * kPi * U(rng);

  // Next goal: of a few random reachable goals, prefer the one whose path starts closest to the
  // current heading (turning in place at 0.4 rad/s is slow, as it is for a real humanoid).
  auto new_goal = [&]() {
    double best = 1e9;
    std::vector<Eigen::Vector2d> best_path;
    for (int tries = 0, found = 0; tries < 40 && found < 6; ++tries) {
      const Eigen::Vector2d g = *map.random_free(rng, &region);
      if ((g - p).norm() < 3.0 && tries < 30) continue;
      // After cutting a corner the walker may stand inside the planning margin: plan from the
      // nearest cell outside it (the straight step there stays in the safety margin).
      const auto from = map.nearest_free(p, 0.6);
      if (!from) break;
      auto pl = map.plan(*from, g);
      if (!pl || pl->size() < 2) continue;
      if (*from != p) pl->insert(pl->begin(), p);
      ++found;
      const Eigen::Vector2d d = (*pl)[1] - p;
      const double cost = std::abs(wrap(std::atan2(d.y(), d.x()) - yaw)) + 0.02 * U(rng);
      if (cost < best) {
        best = cost;
        best_path = *pl;
      }
    }
    path = best_path;
    seg = 1;
  };
  new_goal();
  if (path.size() >= 2) {  // start already walking along the first path (the clip begins mid-walk)
    const Eigen::Vector2d d = path[1] - p;
    yaw = std::atan2(d.y(), d.x());
  }

  Walk out;
  out.duration_ = duration;
  const int n = static_cast<int>(std::ceil((duration + kWarmup + 0.5) / kDt)) + 1;
  out.samples_.reserve(n);
  const double accel = 0.8;  // m/s^2
  for (int k = 0; k < n; ++k) {
    double v_target = 0, w_target = 0;
    if (pause_left > 0) {
      pause_left -= kDt;
      w_target = 0.25 * P.max_turn_rate_radps * std::sin(0.8 * k * kDt + ph[5]);  // looking around
    } else {
      if (path.size() < 2 || seg >= path.size()) new_goal();
      if (path.size() >= 2 && seg < path.size()) {
        // Pure pursuit on a point 0.6 m ahead along the path.
        while (seg + 1 < path.size() && (path[seg] - p).norm() < 0.2) ++seg;
        const Eigen::Vector2d target = path[seg];
        const Eigen::Vector2d d = target - p;
        const double dist_goal = (path.back() - p).norm();
        if (seg + 1 == path.size() && dist_goal < 0.3) {
          path.clear();
          if (U(rng) < P.pause_prob) pause_left = 1.0 + 2.0 * U(rng);
        } else {
          const double err = wrap(std::atan2(d.y(), d.x()) - yaw);
          w_target = std::clamp(1.5 * err, -P.max_turn_rate_radps, P.max_turn_rate_radps);
          // Turn in place for large errors; slow down so the turn radius fits the corridor.
          const double c = std::max(0.0, std::cos(err));
          v_target = std::abs(err) > 0.7 ? 0.0 : P.max_speed_mps * c * c * c;
          v_target = std::min(v_target, 0.6 + 0.8 * dist_goal);
          // Limit curvature: v <= w_max / kappa with kappa ~ |err| / lookahead.
          if (std::abs(err) > 1e-3) v_target = std::min(v_target, P.max_turn_rate_radps * 0.8 / std::abs(err));
        }
      }
    }
    v += std::clamp(v_target - v, -accel * kDt, accel * kDt);
    w += std::clamp(w_target - w, -1.0 * kDt, 1.0 * kDt);
    w = std::clamp(w, -P.max_turn_rate_radps, P.max_turn_rate_radps);
    const double ny = yaw + w * kDt;
    const Eigen::Vector2d np = p + v * kDt * Eigen::Vector2d(std::cos(ny), std::sin(ny));
    if (safety.free(np)) {
      p = np;
      stuck = 0;
    } else {
      // Blocked ahead (after cutting a corner): side-step slowly towards the path target, as a
      // humanoid would, if that stays clear; otherwise stop and replan after a while.
      bool moved = false;
      if (path.size() >= 2 && seg < path.size()) {
        const Eigen::Vector2d d = path[seg] - p;
        if (d.norm() > 1e-6) {
          const Eigen::Vector2d sp = p + 0.3 * kDt * d.normalized();
          if (safety.free(sp)) {
            p = sp;
            v = std::min(v, 0.3);
            moved = true;
          }
        }
      }
      if (!moved) {
        v = 0;
        stuck += kDt;
        if (stuck > 1.5) {
          path.clear();
          stuck = 0;
        }
      }
    }
    yaw = wrap(ny);
    // Gait: step phase advances with speed; bob twice per stride, roll once per stride.
    const double vr = std::min(1.0, v / P.max_speed_mps);
    step_phase += P.step_hz * (0.55 + 0.45 * vr) * (v > 0.05 ? 1.0 : 0.0) * kDt;
    const double t = k * kDt - kWarmup;
    const double z = P.head_height_m - P.bob_m * vr * 0.5 * (1 + std::cos(2 * kPi * step_phase));
    const double pd = P.pitch_sway_deg * kPi / 180, rd = P.roll_sway_deg * kPi / 180;
    const double pitch = pd * (0.5 * vr * std::sin(2 * kPi * step_phase + 0.6) + 0.3 * std::sin(0.7 * t + ph[0]) +
                               0.2 * std::sin(1.9 * t + ph[1]));
    const double roll = rd * (0.6 * vr * std::sin(kPi * step_phase) + 0.25 * std::sin(0.5 * t + ph[2]) +
                              0.15 * std::sin(2.3 * t + ph[3]));
    out.samples_.push_back({p.x(), p.y(), yaw, z, pitch, roll, v, w, step_phase, vr});
  }
  return out;
}

Walk::Sample Walk::at(double t) const {
  const double f = (t + kWarmup) / kDt;
  const int i = std::clamp(static_cast<int>(std::floor(f)), 0, static_cast<int>(samples_.size()) - 2);
  const double s = std::clamp(f - i, 0.0, 1.0);
  const Sample& a = samples_[i];
  const Sample& b = samples_[i + 1];
  Sample r;
  r.x = a.x + s * (b.x - a.x);
  r.y = a.y + s * (b.y - a.y);
  r.yaw = a.yaw + s * wrap(b.yaw - a.yaw);
  r.z = a.z + s * (b.z - a.z);
  r.pitch = a.pitch + s * (b.pitch - a.pitch);
  r.roll = a.roll + s * (b.roll - a.roll);
  r.v = a.v + s * (b.v - a.v);
  r.w = a.w + s * (b.w - a.w);
  r.step_phase = a.step_phase + s * (b.step_phase - a.step_phase);
  r.speed_ratio = a.speed_ratio + s * (b.speed_ratio - a.speed_ratio);
  return r;
}

Transform Walk::T_scene_from_ego(double t) const {
  const Sample s = at(t);
  return make_transform_rpy({s.x, s.y, s.z}, 0, 0, s.yaw);
}
Transform Walk::T_ego_from_rig(double t) const {
  const Sample s = at(t);
  return make_transform_rpy({0, 0, 0}, s.roll, s.pitch, 0);
}
double Walk::speed(double t) const { return at(t).v; }
double Walk::yaw_rate(double t) const { return at(t).w; }
double Walk::arm_swing(double t) const {
  const Sample s = at(t);
  // One arm cycle per stride, in phase with the roll: the arm opposite the stepping leg swings forward.
  return s.speed_ratio * std::sin(kPi * s.step_phase);
}

std::vector<Transform> odometry(const Walk& walk, const std::vector<double>& times, const Transform& T_world_from_scene,
                                const OdometryParams& P, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  const double scale = 1 + P.scale_sigma * N(rng);
  const double yaw_bias = P.yaw_bias_sigma_radpm * N(rng);
  std::vector<Transform> out;
  if (times.empty()) return out;
  Transform est = T_world_from_scene * walk.T_scene_from_ego(times[0]);
  out.push_back(est);
  for (size_t i = 1; i < times.size(); ++i) {
    // Integrate in 10 sub-steps so that noise scales with the distance actually walked.
    const int sub = 10;
    for (int k = 0; k < sub; ++k) {
      const double ta = times[i - 1] + (times[i] - times[i - 1]) * k / sub;
      const double tb = times[i - 1] + (times[i] - times[i - 1]) * (k + 1) / sub;
      const Transform d = walk.T_scene_from_ego(ta).inverse() * walk.T_scene_from_ego(tb);
      const double dist = d.translation().head<2>().norm();
      const double sq = std::sqrt(dist);
      Eigen::Vector3d t = d.translation();
      t.head<2>() *= scale;
      t.x() += P.trans_noise_m_per_sqrt_m * sq * N(rng);
      t.y() += P.trans_noise_m_per_sqrt_m * sq * N(rng);
      t.z() += P.z_noise_m_per_sqrt_m * sq * N(rng);
      const double dyaw = yaw_of(d) + yaw_bias * dist + P.yaw_noise_rad_per_sqrt_m * sq * N(rng);
      const Transform dn = make_transform_rpy(t, 0, 0, dyaw);
      est = est * dn;
    }
    // The estimate is gravity-aligned up to a small white tilt error.
    Transform o = est;
    o.linear() =
        est.linear() * make_transform_rpy({0, 0, 0}, P.tilt_noise_rad * N(rng), P.tilt_noise_rad * N(rng), 0).linear();
    out.push_back(o);
  }
  return out;
}

}  // namespace hocc::sim
