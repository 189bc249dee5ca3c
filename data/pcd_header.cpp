#include "data/pcd_header.h"

#include <cctype>
#include <cstring>
#include <map>

#include "core/error.h"

namespace hocc {

namespace {

// LZF encodes a back reference of at most 264 bytes in 3 bytes, so a block expands at most about
// 88-fold; a header claiming more than this is corrupt (and would cost its claimed size in memory).
constexpr uint64_t kMaxLzfExpansion = 100;
constexpr size_t kMaxFields = 1024;
constexpr uint32_t kMaxCount = 1u << 16;

// The words of a header line split as PCL's reader splits them: at spaces, tabs and carriage
// returns only (a vertical tab, say, is part of a word for PCL, which then read a DATA line of
// one word past its end: std::out_of_range).
std::vector<std::string> tokens_of(const std::string& line) {
  std::vector<std::string> out;
  std::string t;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') {
      if (!t.empty()) out.push_back(t);
      t.clear();
    } else {
      t += c;
    }
  }
  if (!t.empty()) out.push_back(t);
  return out;
}

// The line of `bytes` that starts at *pos (without its '\n'); *pos moves past it.
std::string next_line(const std::string& bytes, size_t* pos) {
  size_t end = bytes.find('\n', *pos);
  if (end == std::string::npos) end = bytes.size();
  std::string line = bytes.substr(*pos, end - *pos);
  *pos = end + 1;
  return line;
}

// A non-negative decimal integer no larger than `max`, digits only (no sign, no exponent).
bool parse_count(const std::string& s, uint64_t max, uint64_t& out) {
  if (s.empty() || s.size() > 20) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    const uint64_t d = uint64_t(c - '0');
    if (v > (max - d) / 10) return false;
    v = v * 10 + d;
  }
  out = v;
  return true;
}

}  // namespace

uint64_t PcdHeader::point_step() const {
  uint64_t step = 0;
  for (size_t i = 0; i < sizes.size(); ++i) step += uint64_t(sizes[i]) * counts[i];
  return step;
}

PcdHeader check_pcd(const std::string& bytes, const std::string& where) {
  auto fail = [&](const std::string& what) { throw InputError(where + ": PCD " + what); };
  if (bytes.empty()) fail("file is empty");
  std::map<std::string, std::vector<std::string>> seen;  // keyword -> its values
  PcdHeader h;
  size_t pos = 0;
  bool have_data = false;
  while (pos < bytes.size() && !have_data) {
    if (bytes.find('\n', pos) == std::string::npos) fail("header has no DATA line");
    std::string line = next_line(bytes, &pos);
    const bool empty = line.empty();  // PCL skips only these (below)
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find('\0') != std::string::npos) fail("header has a NUL byte (not a PCD file?)");
    for (char c : line)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') || c == 0x7f)
        fail("header line '" + line.substr(0, 40) + "' has a control character");
    std::vector<std::string> t = tokens_of(line);
    // PCL skips only truly empty lines: one of blanks (a CRLF file's empty line is "\r") it trims
    // to nothing, takes for the end of the header and reads no FIELDS (a SIGSEGV found by libFuzzer).
    if (t.empty() && !empty) fail("header has a line of only blanks before DATA");
    if (t.empty() || t[0][0] == '#') continue;
    static const char* kKnown[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                   "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    bool known = false;
    for (const char* k : kKnown) known = known || t[0] == k;
    if (!known) fail("header line '" + line.substr(0, 40) + "' has no known keyword");
    if (seen.count(t[0])) fail(t[0] + " is given twice");
    const std::string key = t[0];
    t.erase(t.begin());
    seen[key] = t;
    have_data = key == "DATA";
  }
  if (!have_data) fail("header has no DATA line");
  h.body_offset = pos;
  // PCL's reader does not stop at DATA: it goes on reading lines, skipping empty ones and comments,
  // and takes one whose first word begins with a keyword for header (a second FIELDS, say, then
  // indexes fields that are not there: a crash found by libFuzzer, tests/fuzz/). Such a body is
  // refused; a binary body whose first bytes happen to spell a keyword is one of them.
  for (size_t q = pos; q < bytes.size();) {
    const std::string l = next_line(bytes, &q);
    if (l.empty()) continue;
    size_t a = 0;
    while (a < l.size() && std::isspace(static_cast<unsigned char>(l[a]))) ++a;
    size_t b = a;
    while (b < l.size() && !std::isspace(static_cast<unsigned char>(l[b]))) ++b;
    const std::string word = l.substr(a, b - a);
    if (word.rfind('#', 0) == 0) continue;
    static const char* kRead[] = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                  "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    for (const char* k : kRead)
      if (word.rfind(k, 0) == 0)
        fail(std::string("body begins with a line that PCL's reader takes for header (") + k +
             "): not a PCD file this reader can read safely");
    break;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!seen.count(k)) fail(std::string("header has no ") + k + " line");

  h.fields = seen["FIELDS"];
  const size_t n = h.fields.size();
  if (n == 0 || n > kMaxFields) fail("FIELDS must name 1 to " + std::to_string(kMaxFields) + " fields");
  for (const char* k : {"SIZE", "TYPE"})
    if (seen[k].size() != n)
      fail(std::string(k) + " has " + std::to_string(seen[k].size()) + " values for " + std::to_string(n) + " FIELDS");
  std::vector<std::string> counts = seen.count("COUNT") ? seen["COUNT"] : std::vector<std::string>(n, "1");
  if (counts.size() != n)
    fail("COUNT has " + std::to_string(counts.size()) + " values for " + std::to_string(n) + " FIELDS");
  for (size_t i = 0; i < n; ++i) {
    const std::string& s = seen["SIZE"][i];
    const std::string& ty = seen["TYPE"][i];
    if (s != "1" && s != "2" && s != "4" && s != "8")
      fail("SIZE '" + s + "' of field " + h.fields[i] + " is not 1, 2, 4 or 8");
    if (ty != "I" && ty != "U" && ty != "F") fail("TYPE '" + ty + "' of field " + h.fields[i] + " is not I, U or F");
    const int size = s[0] - '0';
    if (ty == "F" ? (size != 4 && size != 8) : size == 8)
      fail("field " + h.fields[i] + " has TYPE " + ty + " with SIZE " + s + " (supported: F 4/8, I and U 1/2/4)");
    uint64_t c = 0;
    if (!parse_count(counts[i], kMaxCount, c) || c == 0)
      fail("COUNT '" + counts[i] + "' of field " + h.fields[i] + " is not an integer in 1.." +
           std::to_string(kMaxCount));
    h.sizes.push_back(size);
    h.types.push_back(ty[0]);
    h.counts.push_back(uint32_t(c));
  }
  uint64_t dims[3] = {};
  const char* dim_keys[3] = {"WIDTH", "HEIGHT", "POINTS"};
  for (int k = 0; k < 3; ++k) {
    const auto& v = seen[dim_keys[k]];
    if (v.size() != 1 || !parse_count(v[0], UINT32_MAX, dims[k]))
      fail(std::string(dim_keys[k]) + " must be one non-negative integer below 2^32");
  }
  if (dims[0] * dims[1] != dims[2])
    fail("POINTS " + std::to_string(dims[2]) + " is not WIDTH x HEIGHT (" + std::to_string(dims[0]) + " x " +
         std::to_string(dims[1]) + ")");
  h.points = dims[2];
  if (seen.count("VIEWPOINT") && seen["VIEWPOINT"].size() != 7) fail("VIEWPOINT must have 7 values");
  const auto& data = seen["DATA"];
  if (data.size() != 1 || (data[0] != "ascii" && data[0] != "binary" && data[0] != "binary_compressed"))
    fail("DATA must be ascii, binary or binary_compressed");
  h.data = data[0];

  const uint64_t body = bytes.size() - h.body_offset;
  const uint64_t need = h.points * h.point_step();  // < 2^32 * 2^10 * 2^16 * 8: no overflow
  if (h.data == "binary") {
    if (body < need)
      fail("body has " + std::to_string(body) + " bytes for POINTS " + std::to_string(h.points) + " of " +
           std::to_string(h.point_step()) + " bytes (truncated?)");
  } else if (h.data == "binary_compressed") {
    if (body < 8) fail("compressed body is truncated (no size words)");
    uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, bytes.data() + h.body_offset, 4);
    std::memcpy(&uncompressed, bytes.data() + h.body_offset + 4, 4);
    if (uint64_t(compressed) + 8 > body)
      fail("compressed size " + std::to_string(compressed) + " runs past the end of the file (" +
           std::to_string(body - 8) + " bytes left)");
    if (uncompressed != need)
      fail("uncompressed size " + std::to_string(uncompressed) + " is not POINTS x point size (" +
           std::to_string(need) + ")");
    if (need > kMaxLzfExpansion * compressed + 16)
      fail("uncompressed size " + std::to_string(uncompressed) + " cannot come from " + std::to_string(compressed) +
           " compressed bytes");
  } else {
    uint64_t values = 0;
    for (uint32_t c : h.counts) values += c;
    // Every value is at least one character and a separator.
    if (h.points * values > body / 2 + 1)
      fail("body has " + std::to_string(body) + " bytes, too few for POINTS " + std::to_string(h.points) + " in ascii");
    // PCL's ascii reader indexes the words of a line without counting them: a short line made it
    // read past them (SIGSEGV found by libFuzzer, tests/fuzz/). Each of the POINTS lines it reads
    // (blank ones skipped) must have every value.
    uint64_t rows = 0, line_no = 0;
    for (size_t q = h.body_offset; q < bytes.size() && rows < h.points; ++line_no) {
      const std::string l = next_line(bytes, &q);
      bool blank = true;
      for (char c : l) blank = blank && std::isspace(static_cast<unsigned char>(c));
      if (blank) continue;
      const size_t words = tokens_of(l).size();
      if (words < values)
        fail("ascii body line " + std::to_string(line_no + 1) + " has " + std::to_string(words) +
             " values; FIELDS x COUNT is " + std::to_string(values));
      ++rows;
    }
    if (rows < h.points)
      fail("ascii body has " + std::to_string(rows) + " lines for POINTS " + std::to_string(h.points) +
           " (truncated?)");
  }
  return h;
}

}  // namespace hocc
