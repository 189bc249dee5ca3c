#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/npz.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {
fs::path tmpdir() {
  fs::path d = fs::temp_directory_path() / ("hocc_test_npz_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
const fs::path kRef = fs::path(hocc::test::reference_dir()) / "metrics";
}  // namespace

TEST(Npz, ReadsEveryReferenceFile) {
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(kRef)) {
    if (e.path().extension() != ".npz") continue;
    const Npz z = read_npz(e.path());
    EXPECT_FALSE(z.empty()) << e.path();
    for (const auto& [k, a] : z) EXPECT_EQ(a.bytes.size(), a.num_elements() * a.item_size) << e.path() << " " << k;
    ++files;
  }
  EXPECT_GE(files, 10);
}

TEST(Npz, ReferenceShapesAndValues) {
  const Npz z = read_npz(kRef / "rayiou_occ3d_full" / "inputs.npz");
  const auto& gt = npz_get(z, "sem_gt", "inputs.npz", DType::kU8, {3, 200, 200, 16});
  EXPECT_EQ(gt.num_elements(), 3u * 200 * 200 * 16);
  const auto& o1 = npz_get(z, "origins_1", "inputs.npz", DType::kF64, {8, 3});
  EXPECT_EQ(o1.to_vector<double>().size(), 24u);
  const Npz e = read_npz(kRef / "ego_pose_origins" / "inputs.npz");
  const auto names = e.at("scene_name").to_strings();
  ASSERT_EQ(names.size(), 20u);
  EXPECT_FALSE(names[0].empty());
}

TEST(Npz, RoundTripStoredAndDeflate) {
  const fs::path d = tmpdir();
  Npz z;
  z["semantics"] = NpyArray::from<uint8_t>({0, 1, 2, 255, 4, 5}, {1, 2, 3});
  z["mask"] = NpyArray::from<bool>({true, false, true}, {3});
  z["f"] = NpyArray::from<float>({1.5f, -2.25f}, {2});
  z["d"] = NpyArray::from<double>({3.0, 4.0, 5.0, 6.0}, {2, 2});
  z["i"] = NpyArray::from<int32_t>({-7, 8}, {2});
  for (bool compress : {false, true}) {
    const fs::path p = d / (compress ? "c.npz" : "s.npz");
    write_npz(p, z, compress);
    const Npz r = read_npz(p);
    ASSERT_EQ(r.size(), z.size());
    for (const auto& [k, a] : z) {
      EXPECT_EQ(r.at(k).dtype, a.dtype) << k;
      EXPECT_EQ(r.at(k).shape, a.shape) << k;
      EXPECT_EQ(r.at(k).bytes, a.bytes) << k;
    }
  }
  fs::remove_all(d);
}

TEST(Npz, WritingIsDeterministic) {
  const fs::path d = tmpdir();
  Npz z;
  z["a"] = NpyArray::from<uint8_t>(std::vector<uint8_t>(1000, 7), {10, 100});
  write_npz(d / "a.npz", z);
  write_npz(d / "b.npz", z);
  std::ifstream a(d / "a.npz", std::ios::binary), b(d / "b.npz", std::ios::binary);
  std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb);
  fs::remove_all(d);
}

TEST(Npz, TruncatedFileGivesClearError) {
  const fs::path d = tmpdir();
  Npz z;
  z["a"] = NpyArray::from<float>(std::vector<float>(5000, 1.0f), {5000});
  write_npz(d / "t.npz", z, false);
  const auto size = fs::file_size(d / "t.npz");
  fs::resize_file(d / "t.npz", size / 2);
  try {
    read_npz(d / "t.npz");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.npz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_npz(d / "missing.npz"), InputError);
  fs::remove_all(d);
}

TEST(Npz, NpyHeaderIsAlignedLikeNumpy) {
  const auto s = serialize_npy(NpyArray::from<uint8_t>({1, 2, 3}, {3}));
  const size_t header_len = static_cast<uint8_t>(s[8]) | (static_cast<uint8_t>(s[9]) << 8);
  EXPECT_EQ((10 + header_len) % 64, 0u);
  EXPECT_EQ(s[10 + header_len - 1], '\n');
}

TEST(Npz, NumpyReadsWhatWeWrite) {
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) GTEST_SKIP() << "numpy not installed";
  const fs::path d = tmpdir();
  Npz z;
  z["semantics"] = NpyArray::from<uint8_t>({0, 1, 2, 3, 4, 5}, {1, 2, 3});
  z["mask_camera"] = NpyArray::from<bool>({true, false, true, true, false, false}, {1, 2, 3});
  write_npz(d / "labels.npz", z, true);
  const std::string cmd = "/usr/bin/python3 -c \"import numpy as np; z=np.load('" + (d / "labels.npz").string() +
                          "'); assert z['semantics'].dtype==np.uint8 and z['semantics'].shape==(1,2,3);"
                          " assert z['semantics'][0,1,2]==5; assert z['mask_camera'].dtype==bool;"
                          " assert int(z['mask_camera'].sum())==3\"";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  // and numpy's own compressed output reads back here
  const std::string w =
      "/usr/bin/python3 -c \"import numpy as np; np.savez_compressed('" + (d / "np.npz").string() +
      "', a=np.arange(12, dtype=np.int64).reshape(3,4), b=np.asfortranarray(np.arange(6.).reshape(2,3)))\"";
  ASSERT_EQ(std::system(w.c_str()), 0);
  const Npz r = read_npz(d / "np.npz");
  EXPECT_EQ(r.at("a").to_vector<int64_t>()[11], 11);
  EXPECT_EQ(r.at("b").to_vector<double>()[1], 1.0);  // Fortran order converted to C order
  EXPECT_EQ(r.at("b").to_vector<double>()[3], 3.0);
  fs::remove_all(d);
}
