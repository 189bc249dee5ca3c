// Mutation fuzzing of the readers of user files (docs/ROBUSTNESS.md): labels.npz (libzip and the
// NPY parser), lidar.pcd (the header check and PCL's reader), a data config (YAML through the
// strict config reader), dataset.yaml and clip.json (the dataset's checks) and the report manifest.
// Each mutant of a seed must be read, or rejected with an InputError naming the file. Any other
// exception (a library's own error that escaped: exit 1 in the CLI, a bug) fails the test; a crash
// ends the test binary (the sanitizer build of scripts/test.sh runs this file under ASan + UBSan).
// The seeds: valid files written here and the corpus in tests/robustness/corpus/<reader>/.
// Budget per reader: HOCC_FUZZ_SECONDS seconds when set (scripts/test.sh, the long runs of
// results/robustness/), else HOCC_FUZZ_RUNS mutants (300 by default).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>

#include <nlohmann/json.hpp>

#include "common/cli_util.h"
#include "common/readers.h"
#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/occupancy.h"
#include "data/dataset.h"
#include "data/sim/simulator.h"
#include "render/report_manifest.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

int fuzz_runs() {
  const char* env = std::getenv("HOCC_FUZZ_RUNS");
  return env ? std::max(1, std::atoi(env)) : 300;
}

double fuzz_seconds() {
  const char* env = std::getenv("HOCC_FUZZ_SECONDS");
  return env ? std::max(0.0, std::atof(env)) : 0.0;
}

// The contents of the files in `dir` (those ending in `ext`, or all when it is empty), sorted by
// name so that the seeds, and so the mutants, are the same on every machine.
std::vector<std::string> seeds_in(const fs::path& dir, const std::string& ext = "") {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (ext.empty() || e.path().extension() == ext) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<std::string> seeds;
  for (const auto& f : files) seeds.push_back(read_file(f));
  return seeds;
}

// The committed seeds of one reader (tests/robustness/corpus/<reader>/).
std::vector<std::string> corpus(const std::string& reader) {
  return seeds_in(fs::path(hocc::test::source_dir()) / "tests" / "robustness" / "corpus" / reader);
}

using test::put;

// One mutant of `b`: flipped bytes, a truncation, a slice repeated or removed, a line deleted, a
// 32-bit word overwritten, or a number replaced by an extreme value.
std::string mutate(std::string b, std::mt19937& rng) {
  static const std::vector<std::string> numbers = {"0",   "-1",   "4294967296", "1e308", "-1e308", "nan",
                                                   "inf", "1e-9", "99999999",   "",      "\"x\"",  "[]",
                                                   "{}",  "null", "2147483648", "-0",    "1.5",    "true"};
  if (b.empty()) return b;
  switch (rng() % 7) {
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
    case 5:  // a 32-bit word overwritten (sizes in binary headers: NPY's, PCD's compressed block)
      if (b.size() >= 4) {
        static const uint32_t words[] = {0, 1, 0x7fffffffu, 0x80000000u, 0xffffffffu};
        const uint32_t v = rng() % 2 ? words[rng() % 5] : uint32_t(rng());
        std::memcpy(b.data() + rng() % (b.size() - 3), &v, 4);
      }
      break;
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

struct Tally {
  int runs = 0, rejected = 0;
};

// Writes mutants of the seeds (in turn) to `file` and runs `read` on each: it must return or throw
// an InputError that names `names` (the file; for a dataset, the dataset: a mutated dataset.yaml
// can name another clip, whose missing clip.json the error then names). `runs` mutants, or as many
// as HOCC_FUZZ_SECONDS allows. The first seed is left in `file` at the end.
Tally fuzz(const fs::path& file, const std::vector<std::string>& seeds, const std::function<void()>& read,
           uint32_t rng_seed, int runs = fuzz_runs(), std::string names = "") {
  if (names.empty()) names = file.filename().string();
  const double seconds = fuzz_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  const auto time_left = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds;
  };
  std::mt19937 rng(rng_seed);
  Tally t;
  for (; seconds > 0 ? time_left() : t.runs < runs; ++t.runs) {
    const std::string m = mutate(seeds[size_t(t.runs) % seeds.size()], rng);
    put(file, m);
    try {
      read();
    } catch (const InputError& e) {
      ++t.rejected;
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos)
          << "the error does not name " << names << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutant " << t.runs << " of " << file << ": not an InputError: " << e.what();
      // Kept for a look in the working folder (ctest's: the build's tests/robustness/); the
      // temporary folder goes with the test.
      put(fs::current_path() / ("fuzz_failing_" + file.filename().string()), m);
      return t;
    }
  }
  std::printf("fuzz %s: %d mutants, %d rejected\n", file.filename().c_str(), t.runs, t.rejected);
  put(file, seeds.front());
  return t;
}

}  // namespace

TEST(Fuzz, LabelsNpz) {
  test::TempDir dir("fuzz_npz");
  OccupancyFrame o = OccupancyFrame::empty(GridSpec::humanoid(), 0);
  for (size_t v = 0; v < o.size(); v += 97) o.semantics[v] = uint8_t(v % 14), o.mask_camera[v] = 1;
  const fs::path f = dir.dir / "labels.npz";
  write_occupancy(f, o);
  const Tally t = fuzz(
      f, {read_file(f)}, [&] { test::readers::labels_npz(f); }, 1);
  EXPECT_GT(t.rejected, t.runs / 2);  // the mutants do reach the checks
}

TEST(Fuzz, LidarPcd) {
  test::TempDir dir("fuzz_pcd");
  const fs::path f = dir.dir / "lidar.pcd";
  LidarSweep s;  // as the simulator writes it: binary_compressed, every field
  for (int i = 0; i < 64; ++i)
    s.push_back({0.01f * float(i), 1.0f, -0.5f}, 0.25f, uint16_t(i % 40), 0.001f * float(i), uint8_t(i % 7), i % 3);
  write_pcd(f, s);
  std::vector<std::string> seeds{read_file(f)};
  for (const std::string& c : corpus("pcd")) seeds.push_back(c);
  for (const std::string& seed : seeds) {  // the seeds are valid
    test::put(f, seed);
    EXPECT_GT(read_pcd(f).size(), 0u);
  }
  const Tally t = fuzz(
      f, seeds, [&] { test::readers::lidar_pcd(f); }, 6);
  EXPECT_GT(t.rejected, t.runs / 4);
}

TEST(Fuzz, DataConfig) {
  test::TempDir dir("fuzz_data_config");
  const fs::path f = dir.dir / "data.yaml";
  // Every shipped data config is a seed (configs/data/).
  const std::vector<std::string> seeds = seeds_in(fs::path(hocc::test::source_dir()) / "configs" / "data", ".yaml");
  ASSERT_GE(seeds.size(), 2u);
  const Tally t = fuzz(
      f, seeds, [&] { test::readers::data_config(f); }, 2);
  EXPECT_GT(t.rejected, t.runs / 4);
}

TEST(Fuzz, DatasetYamlAndClipJson) {
  test::TempDir dir("fuzz_dataset");
  const fs::path root = test::tiny_cli_dataset(dir.dir / "ds");
  const auto open_all = [&] { test::readers::dataset(root); };
  open_all();                                     // the seeds are valid
  const int runs = std::max(1, fuzz_runs() / 2);  // opening a dataset takes about 0.1 s
  Tally t = fuzz(root / "dataset.yaml", {read_file(root / "dataset.yaml")}, open_all, 3, runs, root.string());
  EXPECT_GT(t.rejected, t.runs / 4);
  const fs::path clip = root / "c0" / "clip.json";
  t = fuzz(
      clip, {read_file(clip)}, [&] { test::readers::clip_json(clip); }, 4, fuzz_runs(), clip.string());
  EXPECT_GT(t.rejected, t.runs / 4);
}

TEST(Fuzz, ReportManifest) {
  test::TempDir dir("fuzz_manifest");
  put(dir.dir / "r" / "RESULT.json", nlohmann::json{{"mIoU", 0.3}, {"RayIoU", 0.4}, {"geometric_IoU", 0.6}}.dump());
  const fs::path f = dir.dir / "manifest.json";
  const std::vector<std::string> seeds = corpus("manifest");  // each names r/RESULT.json
  for (const std::string& seed : seeds) {                     // the seeds are valid
    put(f, seed);
    test::readers::report_manifest(f);
  }
  const Tally t = fuzz(
      f, seeds, [&] { test::readers::report_manifest(f); }, 5);
  EXPECT_GT(t.rejected, t.runs / 4);
}
