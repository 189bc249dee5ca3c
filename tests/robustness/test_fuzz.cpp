// Mutation fuzzing of the readers of user files (docs/ROBUSTNESS.md): labels.npz (libzip and the
// NPY parser), a data config (YAML through the strict config reader), dataset.yaml and clip.json
// (the dataset's checks) and the report manifest. Each mutant of a valid file must be read, or
// rejected with an InputError naming the file. Any other exception (a library's own error that
// escaped: exit 1 in the CLI, a bug) fails the test; a crash ends the test binary (ASan catches
// reads outside a buffer). HOCC_FUZZ_RUNS sets the mutants per reader (300 by default).
#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>

#include <nlohmann/json.hpp>

#include "common/cli_util.h"
#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/occupancy.h"
#include "data/dataset.h"
#include "data/sim/simulator.h"
#include "render/report_manifest.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

int fuzz_runs() {
  const char* env = std::getenv("HOCC_FUZZ_RUNS");
  return env ? std::max(1, std::atoi(env)) : 300;
}

using test::put;

// One mutant of `b`: flipped bytes, a truncation, a slice repeated or removed, a line deleted, or a
// number replaced by an extreme value.
std::string mutate(std::string b, std::mt19937& rng) {
  static const std::vector<std::string> numbers = {"0",   "-1",   "4294967296", "1e308", "-1e308", "nan",
                                                   "inf", "1e-9", "99999999",   "",      "\"x\"",  "[]",
                                                   "{}",  "null", "2147483648", "-0",    "1.5",    "true"};
  if (b.empty()) return b;
  switch (rng() % 6) {
    case 0:
      for (int k = 0, m = 1 + int(rng() % 4); k < m; ++k) b[rng() % b.size()] = char(rng());
      break;
    case 1: b.resize(rng() % b.size()); break;
    case 2: {
      const size_t p = rng() % b.size(), n = std::min<size_t>(b.size() - p, 1 + rng() % 64);
      b.insert(p, b.substr(p, n));
      break;
    }
    case 3: {
      const size_t p = rng() % b.size(), n = std::min<size_t>(b.size() - p, 1 + rng() % 64);
      b.erase(p, n);
      break;
    }
    case 4: {
      const size_t p = b.find('\n', rng() % b.size());
      if (p == std::string::npos) break;
      const size_t q = b.find('\n', p + 1);
      b.erase(p, (q == std::string::npos ? b.size() : q) - p);
      break;
    }
    default: {
      size_t p = rng() % b.size();
      while (p < b.size() && !std::isdigit(static_cast<unsigned char>(b[p]))) ++p;
      size_t q = p;
      while (q < b.size() && (std::isdigit(static_cast<unsigned char>(b[q])) || b[q] == '.')) ++q;
      b.replace(p, q - p, numbers[rng() % numbers.size()]);
    }
  }
  return b;
}

// Writes `runs` mutants of `seed` to `file` and runs `read` on each: it must return or throw an
// InputError that names `names` (the file; for a dataset, the dataset: a mutated dataset.yaml can
// name another clip, whose missing clip.json the error then names). Returns the mutants rejected.
int fuzz(const fs::path& file, const std::string& seed, const std::function<void()>& read, uint32_t rng_seed,
         int runs = fuzz_runs(), std::string names = "") {
  if (names.empty()) names = file.filename().string();
  std::mt19937 rng(rng_seed);
  int rejected = 0;
  for (int run = 0; run < runs; ++run) {
    const std::string m = mutate(seed, rng);
    put(file, m);
    try {
      read();
    } catch (const InputError& e) {
      ++rejected;
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos)
          << "the error does not name " << names << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutant " << run << " of " << file << ": not an InputError: " << e.what();
      put(file.string() + ".failing", m);  // kept beside it for a look
      return rejected;
    }
  }
  put(file, seed);
  return rejected;
}

}  // namespace

TEST(Fuzz, LabelsNpz) {
  test::TempDir dir("fuzz_npz");
  OccupancyFrame o = OccupancyFrame::empty(GridSpec::humanoid(), 0);
  for (size_t v = 0; v < o.size(); v += 97) o.semantics[v] = uint8_t(v % 14), o.mask_camera[v] = 1;
  const fs::path f = dir.dir / "labels.npz";
  write_occupancy(f, o);
  const std::string seed = read_file(f);
  const int rejected = fuzz(
      f, seed, [&] { read_occupancy(f, std::nullopt, false); }, 1);
  EXPECT_GT(rejected, fuzz_runs() / 2);  // the mutants do reach the checks
}

TEST(Fuzz, DataConfig) {
  test::TempDir dir("fuzz_data_config");
  const fs::path f = dir.dir / "data.yaml";
  const std::string seed = read_file(fs::path(HOCC_SOURCE_DIR) / "configs" / "data" / "home_body.yaml");
  const int rejected = fuzz(
      f, seed, [&] { sim::DataConfig::load(f); }, 2);
  EXPECT_GT(rejected, fuzz_runs() / 4);
}

TEST(Fuzz, DatasetYamlAndClipJson) {
  test::TempDir dir("fuzz_dataset");
  const fs::path root = test::tiny_cli_dataset(dir.dir / "ds");
  const auto open_all = [&] {
    const Dataset ds = Dataset::open(root);
    for (const auto& c : ds.meta().clips) ds.clip(c);
  };
  open_all();                                     // the seeds are valid
  const int runs = std::max(1, fuzz_runs() / 2);  // opening a dataset takes about 0.1 s
  int rejected = fuzz(root / "dataset.yaml", read_file(root / "dataset.yaml"), open_all, 3, runs, root.string());
  EXPECT_GT(rejected, runs / 4);
  rejected = fuzz(root / "c0" / "clip.json", read_file(root / "c0" / "clip.json"), open_all, 4, runs, root.string());
  EXPECT_GT(rejected, runs / 4);
}

TEST(Fuzz, ReportManifest) {
  test::TempDir dir("fuzz_manifest");
  put(dir.dir / "r" / "RESULT.json", nlohmann::json{{"mIoU", 0.3}, {"RayIoU", 0.4}, {"geometric_IoU", 0.6}}.dump());
  const nlohmann::json m = {
      {"format", "hocc-report-manifest/1"},
      {"title", "t"},
      {"runs",
       {{{"name", "a"},
         {"method", "HumanoidOcc"},
         {"modality", "camera+lidar"},
         {"frames", 2},
         {"params_m", 1.5},
         {"result", "r/RESULT.json"},
         {"timings_s", {{"train", 10.0}}}},
        {{"name", "b"}, {"method", "BEVDet"}, {"modality", "camera"}, {"result", "r/RESULT.json"}}}},
      {"ablations", {{{"name", "f"}, {"variable", "frames"}, {"runs", {"a", "b"}}}}},
      {"findings", {{{"claim", "a > b"}, {"better", "a"}, {"worse", "b"}, {"metrics", {"mIoU"}}}}}};
  const fs::path f = dir.dir / "manifest.json";
  put(f, m.dump(1));
  render::report::read_manifest(f);  // the seed is valid
  const int rejected = fuzz(
      f, m.dump(1), [&] { render::report::read_manifest(f); }, 5);
  EXPECT_GT(rejected, fuzz_runs() / 4);
}
