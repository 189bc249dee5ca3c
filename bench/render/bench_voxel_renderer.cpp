// Speed of the OSMesa voxel renderer on the report's grid (200 x 200 x 24 at 0.1 m) at 1280 x 720.
// The scene is a deterministic indoor-like layout: a floor, outer and inner walls, furniture blocks
// and a few people, so the number of exposed faces is that of a real frame (printed as a counter).
// Set HOCC_BENCH_DUMP=<folder> to write the rendered images for a look.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "render/voxel_renderer.h"

namespace {

using hocc::GridSpec;
using namespace hocc::render;

std::vector<uint8_t> indoor_scene(const GridSpec& g) {
  std::vector<uint8_t> lab(g.num_voxels(), 0);
  auto fill = [&](int i0, int i1, int j0, int j1, int k0, int k1, uint8_t c) {
    for (int i = std::max(i0, 0); i < std::min(i1, g.dims.x()); ++i)
      for (int j = std::max(j0, 0); j < std::min(j1, g.dims.y()); ++j)
        for (int k = std::max(k0, 0); k < std::min(k1, g.dims.z()); ++k) lab[g.flat(i, j, k)] = c;
  };
  const int X = g.dims.x(), Y = g.dims.y(), Z = g.dims.z();
  fill(0, X, 0, Y, 0, 1, 9);   // floor
  fill(0, X, 0, 2, 0, Z, 10);  // outer walls
  fill(0, X, Y - 2, Y, 0, Z, 10);
  fill(0, 2, 0, Y, 0, Z, 10);
  fill(X - 2, X, 0, Y, 0, Z, 10);
  fill(60, 62, 0, 120, 0, Z, 10);  // inner walls with a door gap
  fill(130, 132, 80, Y, 0, Z, 10);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pos(5, 190), size(4, 18), h(3, 12), cls(3, 8);
  for (int n = 0; n < 40; ++n) {  // furniture
    const int i = pos(rng), j = pos(rng), s = size(rng), t = size(rng);
    fill(i, i + s, j, j + t, 1, 1 + h(rng), uint8_t(cls(rng)));
  }
  for (int n = 0; n < 6; ++n) {  // people
    const int i = pos(rng), j = pos(rng);
    fill(i, i + 5, j, j + 4, 1, 18, 1);
  }
  return lab;
}

hocc::ClassSet bench_classes() {
  hocc::ClassSet cs;
  cs.name = "bench";
  for (int id = 0; id <= 12; ++id)
    cs.classes.push_back({uint8_t(id),
                          "c" + std::to_string(id),
                          {uint8_t(40 + 17 * id), uint8_t(200 - 11 * id), uint8_t((90 * id) % 256)}});
  return cs;
}

void run(benchmark::State& state, const ViewCamera& cam, const char* name) {
  const GridSpec g = GridSpec::humanoid();
  const auto lab = indoor_scene(g);
  const VoxelPalette pal = VoxelPalette::from_classes(bench_classes());
  static Renderer renderer;
  RenderOptions opt;
  opt.msaa_samples = int(state.range(0));
  cv::Mat img;
  for (auto _ : state) {
    img = render_grid(renderer, g, lab, pal, cam, opt);
    benchmark::DoNotOptimize(img.data);
  }
  {
    const VoxelMesh mesh = build_voxel_mesh(g, lab.data(), pal);
    state.counters["faces"] = double(mesh.voxel_faces);
    state.counters["quads"] = double(mesh.num_quads());
  }
  if (const char* dir = std::getenv("HOCC_BENCH_DUMP"))
    cv::imwrite(std::string(dir) + "/" + name + "_msaa" + std::to_string(state.range(0)) + ".png", img);
}

// Worst case for the exposed-face mesh: 10 % of the voxels occupied at random (almost every face exposed).
void BM_RenderNoiseChase(benchmark::State& state) {
  const GridSpec g = GridSpec::humanoid();
  std::vector<uint8_t> lab(g.num_voxels(), 0);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> d(0, 99), c(1, 12);
  for (auto& v : lab) v = d(rng) < 10 ? uint8_t(c(rng)) : 0;
  const VoxelPalette pal = VoxelPalette::from_classes(bench_classes());
  static Renderer renderer;
  RenderOptions opt;
  opt.msaa_samples = int(state.range(0));
  const ViewCamera cam = ViewCamera::chase(g);
  for (auto _ : state) benchmark::DoNotOptimize(render_grid(renderer, g, lab, pal, cam, opt).data);
  {
    const VoxelMesh mesh = build_voxel_mesh(g, lab.data(), pal);
    state.counters["faces"] = double(mesh.voxel_faces);
    state.counters["quads"] = double(mesh.num_quads());
  }
}
BENCHMARK(BM_RenderNoiseChase)->Arg(0)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderChase(benchmark::State& s) { run(s, ViewCamera::chase(GridSpec::humanoid()), "chase"); }
void BM_RenderBirdsEye(benchmark::State& s) {
  run(s, ViewCamera::birds_eye(GridSpec::humanoid(), 1280.0 / 720.0), "birds_eye");
}
void BM_RenderOrbit(benchmark::State& s) { run(s, ViewCamera::orbit(GridSpec::humanoid(), 35), "orbit"); }

void BM_BuildMesh(benchmark::State& state) {
  const GridSpec g = GridSpec::humanoid();
  const auto lab = indoor_scene(g);
  const VoxelPalette pal = VoxelPalette::from_classes(bench_classes());
  for (auto _ : state) benchmark::DoNotOptimize(build_voxel_mesh(g, lab.data(), pal).vertices.data());
}

BENCHMARK(BM_RenderChase)->Arg(0)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderBirdsEye)->Arg(0)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderOrbit)->Arg(0)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
