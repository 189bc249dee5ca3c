// A libFuzzer target of one reader of user files (tests/common/readers.h), chosen at build time by
// HOCC_FUZZ_READER: labels_npz, lidar_pcd, data_config, dataset_yaml, clip_json, report_manifest.
// Each input is written to the file the reader reads; an InputError that names the file is the
// expected rejection, any other exception (std::terminate: exit 1 in the CLI) or a sanitizer report
// is a finding. Run by bench/robustness/fuzz.sh (docs/ROBUSTNESS.md).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "common/cli_util.h"
#include "common/readers.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/occupancy.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

const std::string kReader = HOCC_FUZZ_READER;
fs::path g_dir, g_file, g_root;  // the work folder, the file each input replaces, a dataset's root

void remove_work() {
  std::error_code ec;
  fs::remove_all(g_dir, ec);
}

void read() {
  if (kReader == "labels_npz") return test::readers::labels_npz(g_file);
  if (kReader == "lidar_pcd") return test::readers::lidar_pcd(g_file);
  if (kReader == "data_config") return test::readers::data_config(g_file);
  if (kReader == "report_manifest") return test::readers::report_manifest(g_file);
  if (kReader == "clip_json") return test::readers::clip_json(g_file);
  test::readers::dataset(g_root);  // dataset_yaml
}

}  // namespace

// Sets up the work folder with a valid file of the reader (written as hocc writes it); with
// HOCC_FUZZ_SEED_DIR set, that file is also copied there, as a seed of the corpus.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_dir = fs::temp_directory_path() / ("hocc_fuzz_" + kReader + "_" + std::to_string(::getpid()));
  fs::remove_all(g_dir);
  fs::create_directories(g_dir);
  std::atexit(remove_work);
  if (kReader == "labels_npz") {
    g_file = g_dir / "labels.npz";
    OccupancyFrame o = OccupancyFrame::empty(GridSpec::humanoid(), 0);
    for (size_t v = 0; v < o.size(); v += 97) o.semantics[v] = uint8_t(v % 14), o.mask_camera[v] = 1;
    write_occupancy(g_file, o);
  } else if (kReader == "lidar_pcd") {
    g_file = g_dir / "lidar.pcd";
    LidarSweep s;  // as the simulator writes it: binary_compressed, every field
    for (int i = 0; i < 64; ++i)
      s.push_back({0.01f * float(i), 1.0f, -0.5f}, 0.25f, uint16_t(i % 40), 0.001f * float(i), uint8_t(i % 7), i % 3);
    write_pcd(g_file, s);
  } else if (kReader == "data_config") {
    // Beside the shipped data configs, so that a `base:` among them resolves.
    for (const auto& e : fs::directory_iterator(fs::path(test::source_dir()) / "configs" / "data"))
      fs::copy_file(e.path(), g_dir / e.path().filename());
    g_file = g_dir / "data.yaml";
    fs::copy_file(g_dir / "home_smoke.yaml", g_file);
  } else if (kReader == "report_manifest") {
    // The corpus's manifests (tests/robustness/corpus/manifest/) name r/RESULT.json.
    write_file_atomically(g_dir / "r" / "RESULT.json", "{\"mIoU\": 0.3, \"RayIoU\": 0.4, \"geometric_IoU\": 0.6}");
    g_file = g_dir / "manifest.json";
    fs::copy_file(
        fs::path(test::source_dir()) / "tests" / "robustness" / "corpus" / "manifest" / "seeds_and_reference.json",
        g_file);
  } else if (kReader == "dataset_yaml" || kReader == "clip_json") {
    const fs::path root = test::tiny_cli_dataset(g_dir / "ds");
    if (kReader == "dataset_yaml") g_root = root;  // its errors name the dataset
    g_file = kReader == "dataset_yaml" ? root / "dataset.yaml" : root / "c0" / "clip.json";
  } else {
    std::fprintf(stderr, "fuzz: unknown reader '%s'\n", kReader.c_str());
    std::abort();
  }
  read();  // the seed is valid
  if (const char* d = std::getenv("HOCC_FUZZ_SEED_DIR"))
    fs::copy_file(g_file, fs::path(d) / ("seed_" + g_file.filename().string()), fs::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  write_file_atomically(g_file, std::string(reinterpret_cast<const char*>(data), size));
  try {
    read();
  } catch (const InputError& e) {
    const std::string names = (g_root.empty() ? g_file.filename() : g_root).string();
    if (std::string(e.what()).find(names) == std::string::npos) {
      std::fprintf(stderr, "fuzz: the error does not name %s: %s\n", names.c_str(), e.what());
      std::abort();
    }
  }
  return 0;
}
