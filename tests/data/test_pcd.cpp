// The PCD reader on bad input: every corrupt header or body is an InputError naming the file and
// the header field, never a crash inside PCL (its mutation fuzz: tests/robustness/test_fuzz.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <limits>

#include "common/test_util.h"
#include "core/atomic_file.h"
#include "data/dataset.h"
#include "data/pcd_header.h"

namespace fs = std::filesystem;
using namespace hocc;
using hocc::test::error_of;

namespace {

struct TempPcd {
  fs::path path = fs::temp_directory_path() / ("hocc_pcd_" + std::to_string(::getpid()) + ".pcd");
  ~TempPcd() { fs::remove(path); }
  void write(const std::string& bytes) const {
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
  }
  std::string read() const {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
};

std::string header(const std::string& points, const std::string& data, const std::string& width = "") {
  return "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + (width.empty() ? points : width) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + points + "\nDATA " + data + "\n";
}

// One point at the origin with a fourth field `name` of PCD SIZE and TYPE, holding `v`.
template <typename T>
std::string with_field(const std::string& name, const std::string& size, const std::string& type, T v) {
  std::string value(sizeof v, '\0');
  std::memcpy(value.data(), &v, sizeof v);
  return "VERSION 0.7\nFIELDS x y z " + name + "\nSIZE 4 4 4 " + size + "\nTYPE F F F " + type +
         "\nCOUNT 1 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA binary\n" +
         std::string(12, '\0') + value;
}

std::string binary_body(int points) {
  std::string b(size_t(points) * 12, '\0');
  for (int i = 0; i < points * 3; ++i) {
    const float v = 0.5f * float(i);
    std::memcpy(b.data() + 4 * i, &v, 4);
  }
  return b;
}

// A sweep as the simulator writes it (binary_compressed, every field).
std::string compressed_sweep(const TempPcd& t) {
  LidarSweep s;
  for (int i = 0; i < 200; ++i)
    s.push_back({0.01f * float(i), 1.0f, -0.5f}, 0.25f, uint16_t(i % 40), 0.001f * float(i), uint8_t(i % 7), i % 3);
  write_pcd(t.path, s);
  return t.read();
}

}  // namespace

TEST(Pcd, CorruptHeadersAndBodiesNameTheFileAndField) {
  TempPcd t;
  struct Case {
    std::string bytes, expect;
  };
  std::string compressed = compressed_sweep(t);
  const size_t body = compressed.find("DATA binary_compressed\n") + std::strlen("DATA binary_compressed\n");
  std::string past_end = compressed;  // the claimed compressed size runs past the file
  const uint32_t big = 1u << 30;
  std::memcpy(past_end.data() + body, &big, 4);
  std::string huge = compressed;  // 4 GB claimed: would be allocated before the check failed
  const std::string hdr4g = header("357913941", "binary_compressed");
  huge = hdr4g + compressed.substr(body);
  const std::vector<Case> cases = {
      {"", "PCD file is empty"},
      {"VERSION 0.7\nFIELDS x y z\n", "no DATA line"},
      // A vertical tab between DATA and its value (found by tests/robustness/test_fuzz.cpp): PCL
      // splits at spaces and tabs only and read past the end of its one-word DATA line.
      {header("2", "ascii").replace(header("2", "ascii").find("DATA "), 5, "DATA\v") + "1 2 3\n4 5 6\n",
       "has a control character"},
      {header("-5", "binary", "5"), "POINTS must be one non-negative integer"},
      {header("3", "binary") + binary_body(2), "truncated"},
      {header("3", "binary", "4") + binary_body(3), "POINTS 3 is not WIDTH x HEIGHT"},
      {header("1", "binary").replace(header("1", "binary").find("SIZE 4 4 4"), 10, "SIZE 4 4 3") + binary_body(1),
       "SIZE '3' of field z"},
      {header("1", "binary").replace(header("1", "binary").find("TYPE F F F"), 10, "TYPE F F"), "TYPE has 2 values"},
      {header("1", "ascii").replace(0, 0, "FIELDS a\n") + "1 2 3\n", "FIELDS is given twice"},
      {header("1", "lzma") + binary_body(1), "DATA must be ascii, binary or binary_compressed"},
      {header("1000", "ascii") + "1 2 3\n", "too few for POINTS 1000"},
      {past_end, "runs past the end of the file"},
      {huge, "uncompressed size"},
      {header("1", "binary").replace(0, 0, "NOTAKEY 1\n"), "has no known keyword"},
      // Header lines after DATA (found by libFuzzer, tests/fuzz/): PCL's reader read on past DATA,
      // took the second FIELDS for header and crashed (SIGSEGV in `hocc info`).
      {header("4", "binary") + "# .PCD t\nVERSION 0.7\nFIELDS\xe2" + "ce\nSZ" + std::string(27, '\x3f'),
       "takes for header (VERSION)"},
      {header("4", "binary") + "\n\n# c\n  DATA binary\n" + std::string(48, '\0'), "takes for header (DATA)"},
      // A short ascii line (libFuzzer): PCL indexed words that were not there (SIGSEGV).
      {header("3", "ascii") + "0.5 1.25\n2 0 0.75\n1 2 3\n", "ascii body line 1 has 2 values; FIELDS x COUNT is 3"},
      {header("3", "ascii") + "0.5 1.25 3 4 5 6 7 8 9 10 11\n\n2 0 0.75\n", "ascii body has 2 lines for POINTS 3"},
      // A header line of blanks only (libFuzzer): PCL trimmed it to nothing, ended its header there
      // with no FIELDS and crashed (SIGSEGV); a CRLF file's empty line ("\r") is such a line.
      {"\r\r\r\r\n" + header("1", "binary") + binary_body(1), "a line of only blanks before DATA"},
      {header("1", "binary").replace(0, 0, "# c\r\n\r\n") + binary_body(1), "a line of only blanks before DATA"},
      {header("1", "binary").replace(0, 0, " \t \n") + binary_body(1), "a line of only blanks before DATA"},
      // ring, label, instance stored wider than the sweep holds them (libFuzzer: a U2 label of
      // 20304 was cast to 8 bits, undefined behaviour).
      {with_field("label", "2", "U", uint16_t(20304)), "point 0 has label 20304 (expected 0 to 255)"},
      {with_field("ring", "4", "F", -1.0f), "point 0 has ring -1 (expected 0 to 65535)"},
      {with_field("instance", "8", "F", 1e10), "point 0 has instance 10000000000 (expected -2147483648 to 2147483647)"},
      {with_field("instance", "4", "F", std::nanf("")), "point 0 has instance nan"},
  };
  for (const auto& c : cases) {
    t.write(c.bytes);
    const std::string e = error_of([&] { read_pcd(t.path); });
    EXPECT_NE(e.find(t.path.string() + ": "), std::string::npos) << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected '" << c.expect << "', got: " << e;
  }
}

TEST(Pcd, ValidFilesOfEveryLayoutStillRead) {
  TempPcd t;
  t.write(header("3", "binary") + binary_body(3));
  LidarSweep s = read_pcd(t.path);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_FLOAT_EQ(s.xyz_m[2].z(), 4.0f);
  t.write(header("0", "binary"));
  EXPECT_EQ(read_pcd(t.path).size(), 0u);
  compressed_sweep(t);
  s = read_pcd(t.path);
  ASSERT_EQ(s.size(), 200u);
  EXPECT_EQ(s.ring[41], 1);
  EXPECT_EQ(s.instance[5], 2);
  // Wider or other stored types read when the value fits the sweep's.
  t.write(with_field("label", "2", "U", uint16_t(255)));
  EXPECT_EQ(read_pcd(t.path).label[0], 255);
  t.write(with_field("instance", "8", "F", -2147483648.0));
  EXPECT_EQ(read_pcd(t.path).instance[0], std::numeric_limits<int32_t>::min());
}
