// A strict check of a PCD file's header and of its body's size, made before PCL reads the file:
// PCL's reader trusts the header (a 0-byte file, a POINTS line larger than the body or a claimed
// compressed size past the end of the file make it read outside its mapping, or allocate what the
// header claims), so every field is parsed and checked against the file's real size first.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hocc {

/// What the header says, once it has been checked.
struct PcdHeader {
  std::vector<std::string> fields;  ///< field names, in order
  std::vector<int> sizes;           ///< bytes per value: 1, 2, 4 or 8
  std::vector<char> types;          ///< 'I', 'U' or 'F'
  std::vector<uint32_t> counts;     ///< values per field (COUNT; 1 when absent)
  uint64_t points = 0;              ///< WIDTH * HEIGHT (= POINTS)
  std::string data;                 ///< "ascii", "binary" or "binary_compressed"
  uint64_t body_offset = 0;         ///< byte offset of the first byte after the DATA line
  uint64_t point_step() const;      ///< bytes per point in the binary layouts
};

/// Parses and checks the header of the PCD file whose whole content is `bytes`, and checks that
/// the body after it can hold `points` points (for binary_compressed: that the compressed block
/// lies inside the file and its uncompressed size is the header's). Throws InputError
/// "<where>: PCD <field> ..." naming the offending header field.
PcdHeader check_pcd(const std::string& bytes, const std::string& where);

}  // namespace hocc
