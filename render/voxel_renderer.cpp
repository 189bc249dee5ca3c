#include "render/voxel_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glext.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace hocc::render {

VoxelPalette VoxelPalette::from_classes(const ClassSet& classes) {
  VoxelPalette p;
  for (int id = 0; id < 256; ++id) {
    p.color[id] = {255, 0, 255};
    p.drawn[id] = true;
  }
  for (const auto& c : classes.classes) p.color[c.id] = c.color;
  p.drawn[classes.free_id] = false;
  p.drawn[classes.ignore_id] = false;
  return p;
}

// ---------------------------------------------------------------- camera

Eigen::Matrix4d ViewCamera::view_matrix() const {
  const Eigen::Vector3d f = (target_m - eye_m).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-9) s = f.cross(Eigen::Vector3d::UnitX());  // up parallel to the view axis
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye_m);
  m(1, 3) = -u.dot(eye_m);
  m(2, 3) = f.dot(eye_m);
  return m;
}

Eigen::Matrix4d ViewCamera::projection_matrix(double aspect) const {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  const double n = near_m, f = far_m;
  if (orthographic) {
    const double t = ortho_height_m / 2, r = t * aspect;
    p(0, 0) = 1 / r;
    p(1, 1) = 1 / t;
    p(2, 2) = -2 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1;
  } else {
    const double t = 1.0 / std::tan(fov_y_deg * M_PI / 360.0);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2 * f * n / (f - n);
    p(3, 2) = -1;
  }
  return p;
}

std::optional<Eigen::Vector2d> ViewCamera::project(const Eigen::Vector3d& p, int width, int height) const {
  const Eigen::Vector4d c = projection_matrix(double(width) / height) * view_matrix() * p.homogeneous();
  if (c.w() <= 1e-12) return std::nullopt;
  const Eigen::Vector3d ndc = c.head<3>() / c.w();
  if (std::abs(ndc.z()) > 1) return std::nullopt;
  // Window x of pixel centre i is i + 0.5; image rows run top-down while GL's run bottom-up.
  return Eigen::Vector2d((ndc.x() + 1) / 2 * width - 0.5, (1 - ndc.y()) / 2 * height - 0.5);
}

ViewCamera ViewCamera::birds_eye(const GridSpec& grid, double aspect) {
  ViewCamera c;
  const Eigen::Vector3d ctr = (grid.min_m + grid.max_m) / 2;
  c.orthographic = true;
  c.eye_m = Eigen::Vector3d(ctr.x(), ctr.y(), grid.max_m.z() + 10);
  c.target_m = Eigen::Vector3d(ctr.x(), ctr.y(), grid.min_m.z());
  c.up = Eigen::Vector3d::UnitX();
  const double ex = grid.max_m.x() - grid.min_m.x(), ey = grid.max_m.y() - grid.min_m.y();
  // Image height spans x, image width spans y.
  c.ortho_height_m = 1.04 * std::max(ex, ey / aspect);
  c.near_m = 0.1;
  c.far_m = (grid.max_m.z() - grid.min_m.z()) + 20;
  return c;
}

ViewCamera ViewCamera::chase(const GridSpec& grid) {
  ViewCamera c;
  const double ex = grid.max_m.x() - grid.min_m.x();
  const double ext = std::max(ex, grid.max_m.y() - grid.min_m.y());
  c.eye_m = Eigen::Vector3d(grid.min_m.x() - 0.05 * ex, 0, grid.max_m.z() + 0.45 * ext);
  c.target_m = Eigen::Vector3d(0.15 * ex + (grid.min_m.x() + grid.max_m.x()) / 2, 0, grid.min_m.z());
  c.fov_y_deg = 55;
  return c;
}

ViewCamera ViewCamera::orbit(const GridSpec& grid, double azimuth_deg, double elevation_deg) {
  ViewCamera c;
  const Eigen::Vector3d ctr = (grid.min_m + grid.max_m) / 2;
  const double diag = (grid.max_m - grid.min_m).norm();
  c.fov_y_deg = 45;
  const double dist = 0.45 * diag / std::tan(c.fov_y_deg * M_PI / 360.0);
  const double a = azimuth_deg * M_PI / 180, e = elevation_deg * M_PI / 180;
  c.target_m = ctr;
  c.eye_m = ctr + dist * Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  return c;
}

ViewCamera view_by_name(const std::string& name, const GridSpec& grid, double aspect) {
  if (name == "bev" || name == "birds_eye") return ViewCamera::birds_eye(grid, aspect);
  if (name == "chase") return ViewCamera::chase(grid);
  if (name == "orbit") return ViewCamera::orbit(grid, 35);
  if (name.rfind("orbit:", 0) == 0) {
    try {
      size_t used = 0;
      const double az = std::stod(name.substr(6), &used);
      if (used == name.size() - 6 && std::isfinite(az)) return ViewCamera::orbit(grid, az);
    } catch (const std::exception&) {}
  }
  throw InputError("view '" + name + "': expected bev, chase, orbit or orbit:<azimuth degrees>");
}

// ---------------------------------------------------------------- mesh

namespace {

void add_quad(VoxelMesh& m, const Eigen::Vector3f q[4], const Rgb& col, int nx, int ny, int nz, bool lit,
              const uint16_t uv[4][2]) {
  const uint32_t base = static_cast<uint32_t>(m.vertices.size());
  for (int k = 0; k < 4; ++k)
    m.vertices.push_back({q[k].x(), q[k].y(), q[k].z(), col[0], col[1], col[2], 255, int8_t(nx * 127), int8_t(ny * 127),
                          int8_t(nz * 127), int8_t(lit ? 1 : 0), uv[k][0], uv[k][1]});
  for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
}

void add_quad(VoxelMesh& m, const Eigen::Vector3f q[4], const Rgb& col, int nx, int ny, int nz, bool lit) {
  const uint16_t uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  add_quad(m, q, col, nx, ny, nz, lit, uv);
}

}  // namespace

VoxelMesh build_voxel_mesh(const GridSpec& grid, const uint8_t* labels, const VoxelPalette& palette, bool merge) {
  VoxelMesh m;
  if (!labels) return m;
  const int dims[3] = {grid.dims.x(), grid.dims.y(), grid.dims.z()};
  const float vox = static_cast<float>(grid.voxel_m);
  const Eigen::Vector3f mn = grid.min_m.cast<float>();
  std::vector<uint8_t> drawn(grid.num_voxels());
  for (size_t n = 0; n < drawn.size(); ++n) drawn[n] = palette.drawn[labels[n]];
  // For each face direction (axis a, sign s): one pass over the grid in memory order marks the
  // exposed faces by class in per-slice 2D masks over the other two axes (u, v); each slice's mask
  // is then covered with rectangles.
  std::vector<int16_t> masks(grid.num_voxels());
  const int X = dims[0], Y = dims[1], Z = dims[2];
  for (int a = 0; a < 3; ++a) {
    const int ua = (a + 1) % 3, va = (a + 2) % 3;
    const int U = dims[ua], V = dims[va];
    for (int s = -1; s <= 1; s += 2) {
      int nrm[3] = {0, 0, 0};
      nrm[a] = s;
      const Eigen::Vector3f n = Eigen::Vector3i(nrm[0], nrm[1], nrm[2]).cast<float>();
      const ptrdiff_t step = a == 0 ? ptrdiff_t(Y) * Z : a == 1 ? Z : 1;  // flat offset of the neighbour
      std::vector<uint8_t> slice_any(dims[a], 0);
      size_t f = 0;
      for (int i = 0; i < X; ++i)
        for (int j = 0; j < Y; ++j)
          for (int k = 0; k < Z; ++k, ++f) {
            const int p[3] = {i, j, k};
            int16_t id = -1;
            if (drawn[f]) {
              const int q = p[a] + s;
              if (q < 0 || q >= dims[a] || !drawn[size_t(ptrdiff_t(f) + s * step)]) {
                id = labels[f];
                slice_any[p[a]] = 1;
              }
            }
            masks[(size_t(p[a]) * V + p[va]) * U + p[ua]] = id;
          }
      for (int c = 0; c < dims[a]; ++c) {
        if (!slice_any[c]) continue;
        int16_t* mask = masks.data() + size_t(c) * U * V;
        const float plane = float(c + (s > 0 ? 1 : 0));
        for (int iv = 0; iv < V; ++iv)
          for (int iu = 0; iu < U;) {
            const int id = mask[size_t(iv) * U + iu];
            if (id < 0) {
              ++iu;
              continue;
            }
            int w = 1, h = 1;
            if (merge) {
              while (iu + w < U && mask[size_t(iv) * U + iu + w] == id && w < 65535) ++w;
              for (bool grow = true; grow && iv + h < V && h < 65535;) {
                for (int k = 0; k < w; ++k)
                  if (mask[size_t(iv + h) * U + iu + k] != id) {
                    grow = false;
                    break;
                  }
                if (grow) ++h;
              }
            }
            for (int dv = 0; dv < h; ++dv)
              for (int k = 0; k < w; ++k) mask[size_t(iv + dv) * U + iu + k] = -1;
            m.voxel_faces += size_t(w) * h;
            // Corners (u, v) offsets (0,0), (w,0), (w,h), (0,h); reversed when that is clockwise from outside.
            const int off[4][2] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
            Eigen::Vector3f q[4];
            uint16_t uv[4][2];
            for (int k = 0; k < 4; ++k) {
              float g[3];
              g[a] = plane, g[ua] = float(iu + off[k][0]), g[va] = float(iv + off[k][1]);
              q[k] = mn + vox * Eigen::Vector3f(g[0], g[1], g[2]);
              uv[k][0] = uint16_t(off[k][0]);
              uv[k][1] = uint16_t(off[k][1]);
            }
            if ((q[1] - q[0]).cross(q[2] - q[0]).dot(n) < 0) {
              std::swap(q[1], q[3]);
              std::swap(uv[1], uv[3]);
            }
            add_quad(m, q, palette.color[id], nrm[0], nrm[1], nrm[2], true, uv);
            iu += w;
          }
      }
    }
  }
  return m;
}

// ---------------------------------------------------------------- GL renderer

namespace {

const char* kVertexShader = R"(#version 450 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec4 color;
layout(location = 2) in vec4 normal_lit;
layout(location = 3) in vec2 uv;  // voxels along the face rectangle
uniform mat4 mvp;
uniform float point_size;
out vec4 v_color;
flat out vec4 v_normal_lit;
out vec2 v_uv;
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  gl_PointSize = point_size;
  v_color = color;
  v_normal_lit = normal_lit;
  v_uv = uv;
}
)";

// Shading is a fixed factor per face orientation (legible, and top faces keep the palette colour
// exactly in the bird's-eye view); edges are a rim of ~1 pixel found with screen-space derivatives.
const char* kFragmentShader = R"(#version 450 core
in vec4 v_color;
flat in vec4 v_normal_lit;
in vec2 v_uv;
uniform int lighting;
uniform int edges;
out vec4 frag;
void main() {
  vec3 c = v_color.rgb;
  vec3 n = v_normal_lit.xyz;
  if (v_normal_lit.w > 0.0) {
    if (lighting != 0) {
      float s = n.z > 0.5 ? 1.0 : (n.z < -0.5 ? 0.5 : (abs(n.x) > 0.5 ? 0.82 : 0.68));
      c *= s;
    }
    if (edges != 0) {
      vec2 f = fract(v_uv);
      float d = min(min(f.x, 1.0 - f.x), min(f.y, 1.0 - f.y));
      float w = max(fwidth(v_uv.x), fwidth(v_uv.y));
      float e = smoothstep(0.5 * w, 1.5 * w, d);
      // Faces only a few pixels wide would turn into a dark moire: fade the rim out there.
      float strength = 1.0 - smoothstep(0.12, 0.3, w);
      c = mix(c * mix(1.0, 0.45, strength), c, e);
    }
  }
  frag = vec4(c, 1.0);
}
)";

GLuint compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("render: shader compile failed: ") + log);
  }
  return s;
}

void append_lines_box(VoxelMesh& lines, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Rgb& col) {
  auto P = [&](int i, int j, int k) {
    return Eigen::Vector3f(i ? b.x() : a.x(), j ? b.y() : a.y(), k ? b.z() : a.z());
  };
  const int e[12][6] = {{0, 0, 0, 1, 0, 0}, {0, 1, 0, 1, 1, 0}, {0, 0, 1, 1, 0, 1}, {0, 1, 1, 1, 1, 1},
                        {0, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0}, {0, 0, 1, 0, 1, 1}, {1, 0, 1, 1, 1, 1},
                        {0, 0, 0, 0, 0, 1}, {1, 0, 0, 1, 0, 1}, {0, 1, 0, 0, 1, 1}, {1, 1, 0, 1, 1, 1}};
  for (const auto& r : e)
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3f p = P(r[3 * s], r[3 * s + 1], r[3 * s + 2]);
      lines.indices.push_back(static_cast<uint32_t>(lines.vertices.size()));
      lines.vertices.push_back({p.x(), p.y(), p.z(), col[0], col[1], col[2], 255, 0, 0, 0, 0, 0, 0});
    }
}

// Forward arrow at the ego origin (head height), and a thin pole down to the grid floor.
void append_ego_marker(VoxelMesh& tris, const GridSpec& grid) {
  const Rgb col{20, 20, 20};
  const float L = static_cast<float>(std::max(0.4, 0.025 * (grid.max_m.x() - grid.min_m.x())));
  const Eigen::Vector3f tip(L, 0, 0), l(-0.5f * L, 0.45f * L, 0), r(-0.5f * L, -0.45f * L, 0);
  const Eigen::Vector3f q[4] = {l, r, tip, tip};
  VoxelMesh tmp;
  add_quad(tmp, q, col, 0, 0, 1, false);
  const float w = 0.05f * L, z0 = static_cast<float>(grid.min_m.z());
  const Eigen::Vector3f pole_a[4] = {{-w, -w, z0}, {w, w, z0}, {w, w, 0}, {-w, -w, 0}};
  const Eigen::Vector3f pole_b[4] = {{-w, w, z0}, {w, -w, z0}, {w, -w, 0}, {-w, w, 0}};
  add_quad(tmp, pole_a, col, 0, 0, 1, false);
  add_quad(tmp, pole_b, col, 0, 0, 1, false);
  const uint32_t base = static_cast<uint32_t>(tris.vertices.size());
  for (auto& vtx : tmp.vertices) {
    tris.vertices.push_back(vtx);
  }
  for (uint32_t idx : tmp.indices) tris.indices.push_back(base + idx);
}

}  // namespace

struct Renderer::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> buffer;  // RGBA, bottom-up rows, OSMesa's colour buffer
  int width = 0, height = 0;
  GLuint program = 0, vao = 0, vbo = 0, ibo = 0;
  GLuint fbo = 0, rb_color = 0, rb_depth = 0;
  int fbo_w = 0, fbo_h = 0, fbo_samples = 0;
  GLint loc_mvp = -1, loc_point = -1, loc_light = -1, loc_edges = -1;

  void make_current(int w, int h) {
    if (w != width || h != height) {
      buffer.assign(size_t(w) * h * 4, 0);
      width = w;
      height = h;
    }
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, w, h))
      throw std::runtime_error("render: OSMesaMakeCurrent failed");
  }

  void setup_gl() {
    GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader), fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) throw std::runtime_error("render: shader link failed");
    glDeleteShader(vs);
    glDeleteShader(fs);
    loc_mvp = glGetUniformLocation(program, "mvp");
    loc_point = glGetUniformLocation(program, "point_size");
    loc_light = glGetUniformLocation(program, "lighting");
    loc_edges = glGetUniformLocation(program, "edges");
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ibo);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    const GLsizei stride = sizeof(VoxelMesh::Vertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(12));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_BYTE, GL_TRUE, stride, reinterpret_cast<void*>(16));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_UNSIGNED_SHORT, GL_FALSE, stride, reinterpret_cast<void*>(20));
    glBindVertexArray(0);
  }

  void ensure_fbo(int w, int h, int samples) {
    if (fbo && fbo_w == w && fbo_h == h && fbo_samples == samples) return;
    if (fbo) {
      glDeleteFramebuffers(1, &fbo);
      glDeleteRenderbuffers(1, &rb_color);
      glDeleteRenderbuffers(1, &rb_depth);
    }
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &rb_color);
    glGenRenderbuffers(1, &rb_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_color);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("render: multisample framebuffer incomplete");
    fbo_w = w;
    fbo_h = h;
    fbo_samples = samples;
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) throw std::runtime_error("render: OSMesa could not create an OpenGL 4.5 core context");
  impl_->make_current(16, 16);
  impl_->setup_gl();
}

Renderer::~Renderer() {
  if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

std::string Renderer::gl_info() const {
  impl_->make_current(std::max(impl_->width, 1), std::max(impl_->height, 1));
  auto s = [](GLenum e) {
    const GLubyte* p = glGetString(e);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string("?");
  };
  return s(GL_RENDERER) + " | " + s(GL_VERSION);
}

cv::Mat Renderer::render(const RenderScene& scene, const ViewCamera& camera, const RenderOptions& opt) {
  if (opt.width <= 0 || opt.height <= 0 || opt.width > 8192 || opt.height > 8192)
    throw std::invalid_argument("render: image size must be in 1..8192");
  if (scene.labels && (!scene.grid || !scene.palette))
    throw std::invalid_argument("render: labels need a grid and a palette");
  Impl& im = *impl_;
  im.make_current(opt.width, opt.height);

  // Geometry: voxel faces (+ ego marker) as triangles, bounds as lines, points.
  VoxelMesh tris = scene.labels ? build_voxel_mesh(*scene.grid, scene.labels, *scene.palette) : VoxelMesh{};
  VoxelMesh lines;
  if (scene.grid && opt.draw_bounds)
    append_lines_box(lines, scene.grid->min_m.cast<float>(), scene.grid->max_m.cast<float>(), {90, 90, 90});
  VoxelMesh ego;
  if (scene.grid && opt.draw_ego) append_ego_marker(ego, *scene.grid);
  VoxelMesh pts;
  if (scene.points) {
    if (scene.points->rgb.size() != scene.points->xyz_ego_m.size())
      throw std::invalid_argument("render: point colours and positions differ in number");
    pts.vertices.reserve(scene.points->xyz_ego_m.size());
    for (size_t i = 0; i < scene.points->xyz_ego_m.size(); ++i) {
      const auto& p = scene.points->xyz_ego_m[i];
      const Rgb& c = scene.points->rgb[i];
      pts.vertices.push_back({p.x(), p.y(), p.z(), c[0], c[1], c[2], 255, 0, 0, 0, 0, 0, 0});
    }
  }

  const bool msaa = opt.msaa_samples > 1;
  if (msaa) {
    im.ensure_fbo(opt.width, opt.height, opt.msaa_samples);
    glBindFramebuffer(GL_FRAMEBUFFER, im.fbo);
  } else {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  glViewport(0, 0, opt.width, opt.height);
  glClearColor(opt.background[0] / 255.f, opt.background[1] / 255.f, opt.background[2] / 255.f, 1.f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glEnable(GL_PROGRAM_POINT_SIZE);

  const Eigen::Matrix4f mvp =
      (camera.projection_matrix(double(opt.width) / opt.height) * camera.view_matrix()).cast<float>();
  glUseProgram(im.program);
  glUniformMatrix4fv(im.loc_mvp, 1, GL_FALSE, mvp.data());  // Eigen is column-major, as GL expects
  glUniform1i(im.loc_light, opt.lighting ? 1 : 0);
  glUniform1i(im.loc_edges, opt.edges ? 1 : 0);
  glUniform1f(im.loc_point, scene.points ? scene.points->size_px : 1.f);
  glBindVertexArray(im.vao);

  auto draw = [&](const VoxelMesh& m, GLenum mode, bool indexed) {
    if (m.vertices.empty()) return;
    glBindBuffer(GL_ARRAY_BUFFER, im.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(m.vertices.size() * sizeof(VoxelMesh::Vertex)), m.vertices.data(),
                 GL_STREAM_DRAW);
    if (indexed) {
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * 4), m.indices.data(), GL_STREAM_DRAW);
      glDrawElements(mode, GLsizei(m.indices.size()), GL_UNSIGNED_INT, nullptr);
    } else {
      glDrawArrays(mode, 0, GLsizei(m.vertices.size()));
    }
  };
  draw(tris, GL_TRIANGLES, true);
  // The ego marker's triangles are double-sided; draw them with culling off.
  glDisable(GL_CULL_FACE);
  draw(ego, GL_TRIANGLES, true);
  draw(lines, GL_LINES, true);
  draw(pts, GL_POINTS, false);
  glBindVertexArray(0);

  if (msaa) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, im.fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, opt.width, opt.height, 0, 0, opt.width, opt.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  glFinish();
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("render: OpenGL error " + std::to_string(err));

  // OSMesa's buffer is RGBA with the bottom row first.
  cv::Mat rgba(opt.height, opt.width, CV_8UC4, im.buffer.data());
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);
  return bgr;
}

cv::Mat render_grid(Renderer& renderer, const GridSpec& grid, const std::vector<uint8_t>& labels,
                    const VoxelPalette& palette, const ViewCamera& camera, const RenderOptions& options) {
  if (labels.size() != grid.num_voxels())
    throw std::invalid_argument("render_grid: " + std::to_string(labels.size()) + " labels for a grid of " +
                                grid.describe());
  RenderScene s;
  s.grid = &grid;
  s.labels = labels.data();
  s.palette = &palette;
  return renderer.render(s, camera, options);
}

}  // namespace hocc::render
