// NPY and NPZ files, as numpy writes and reads them.
//
// An NPY file holds one n-dimensional array in C (row-major) order; an NPZ file is a zip archive
// of NPY members named "<key>.npy", stored or deflate-compressed (np.savez / np.savez_compressed).
// Supported element types: bool, u1, i1, u2, i2, u4, i4, u8, i8, f2 (raw only), f4, f8, and the
// fixed-width unicode strings "<U<n>" (read only, for names stored by numpy). Little-endian only.
// Fortran-order arrays are converted to C order on reading. Writing is deterministic (fixed zip
// timestamps, fixed member order) so the same arrays give the same bytes.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace hocc {

/// Element type of an array, with numpy's descr string (for example "|u1", "<f4").
enum class DType { kBool, kU8, kI8, kU16, kI16, kU32, kI32, kU64, kI64, kF16, kF32, kF64, kUnicode };

/// Size in bytes of one element (kUnicode: per character, see NpyArray::item_size).
size_t dtype_size(DType t);
/// numpy's descr for a type ("|b1", "<f8", ...).
std::string dtype_descr(DType t);

template <typename T>
struct DTypeOf;
template <>
struct DTypeOf<bool> {
  static constexpr DType value = DType::kBool;
};
template <>
struct DTypeOf<uint8_t> {
  static constexpr DType value = DType::kU8;
};
template <>
struct DTypeOf<int8_t> {
  static constexpr DType value = DType::kI8;
};
template <>
struct DTypeOf<uint16_t> {
  static constexpr DType value = DType::kU16;
};
template <>
struct DTypeOf<int16_t> {
  static constexpr DType value = DType::kI16;
};
template <>
struct DTypeOf<uint32_t> {
  static constexpr DType value = DType::kU32;
};
template <>
struct DTypeOf<int32_t> {
  static constexpr DType value = DType::kI32;
};
template <>
struct DTypeOf<uint64_t> {
  static constexpr DType value = DType::kU64;
};
template <>
struct DTypeOf<int64_t> {
  static constexpr DType value = DType::kI64;
};
template <>
struct DTypeOf<float> {
  static constexpr DType value = DType::kF32;
};
template <>
struct DTypeOf<double> {
  static constexpr DType value = DType::kF64;
};

/// One array: element type, shape and the raw little-endian bytes in C order.
struct NpyArray {
  DType dtype = DType::kU8;
  std::vector<size_t> shape;
  size_t item_size = 1;        ///< bytes per element (for kUnicode: 4 * characters)
  std::vector<uint8_t> bytes;  ///< size() == item_size * num_elements()

  size_t num_elements() const;
  std::string shape_string() const;  ///< "(200, 200, 16)"

  /// Creates an array of the given type and shape, zero-filled.
  template <typename T>
  static NpyArray zeros(std::vector<size_t> shape) {
    NpyArray a;
    a.dtype = DTypeOf<T>::value;
    a.item_size = sizeof(T);
    a.shape = std::move(shape);
    a.bytes.assign(a.num_elements() * sizeof(T), 0);
    return a;
  }
  /// Creates an array from values (copied).
  template <typename T>
  static NpyArray from(const std::vector<T>& values, std::vector<size_t> shape) {
    NpyArray a = zeros<T>(std::move(shape));
    if (a.num_elements() != values.size())
      throw std::invalid_argument("NpyArray::from: shape does not match the number of values");
    if constexpr (std::is_same_v<T, bool>) {
      for (size_t i = 0; i < values.size(); ++i) a.bytes[i] = values[i] ? 1 : 0;
    } else if (!values.empty()) {
      std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
    }
    return a;
  }
  template <typename T>
  const T* data() const {
    check_type(DTypeOf<T>::value);
    return reinterpret_cast<const T*>(bytes.data());
  }
  template <typename T>
  T* data() {
    check_type(DTypeOf<T>::value);
    return reinterpret_cast<T*>(bytes.data());
  }
  /// Copies the values into a vector of T, converting from any numeric dtype (bool -> 0/1).
  template <typename T>
  std::vector<T> to_vector() const;
  /// Strings of a kUnicode array (UTF-32 code points below 128 only; others become '?').
  std::vector<std::string> to_strings() const;

  void check_type(DType t) const;
};

/// Arrays by key, in key order (std::map), so that writing is deterministic.
using Npz = std::map<std::string, NpyArray>;

/// Parses NPY bytes. `where` names the source in error messages.
NpyArray parse_npy(const uint8_t* data, size_t size, const std::string& where);
/// Serialises an array as NPY version 1.0 bytes (header padded to 64 bytes, as numpy does).
std::string serialize_npy(const NpyArray& a);

NpyArray read_npy(const std::filesystem::path& path);
void write_npy(const std::filesystem::path& path, const NpyArray& a);

/// Reads every member of an NPZ. Throws InputError naming the file (and member) when it is
/// missing, truncated, not a zip, or holds a malformed member.
Npz read_npz(const std::filesystem::path& path);
/// Writes an NPZ atomically (temporary file + rename). `compress` = deflate (np.savez_compressed).
void write_npz(const std::filesystem::path& path, const Npz& arrays, bool compress = true);

/// Looks up `key` and checks its dtype and (when non-empty) shape; the error names file and key.
const NpyArray& npz_get(const Npz& npz, const std::string& key, const std::string& where, DType dtype,
                        const std::vector<size_t>& shape = {});

// ---- implementation of the templates ----
namespace detail {
template <typename Src, typename T>
void convert_all(const uint8_t* src, size_t n, std::vector<T>& out) {
  for (size_t i = 0; i < n; ++i) {
    Src v;
    std::memcpy(&v, src + i * sizeof(Src), sizeof(Src));
    out[i] = static_cast<T>(v);
  }
}
}  // namespace detail

template <typename T>
std::vector<T> NpyArray::to_vector() const {
  const size_t n = num_elements();
  std::vector<T> out(n);
  const uint8_t* s = bytes.data();
  switch (dtype) {
    case DType::kBool:
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<T>(s[i] != 0);
      break;
    case DType::kU8: detail::convert_all<uint8_t>(s, n, out); break;
    case DType::kI8: detail::convert_all<int8_t>(s, n, out); break;
    case DType::kU16: detail::convert_all<uint16_t>(s, n, out); break;
    case DType::kI16: detail::convert_all<int16_t>(s, n, out); break;
    case DType::kU32: detail::convert_all<uint32_t>(s, n, out); break;
    case DType::kI32: detail::convert_all<int32_t>(s, n, out); break;
    case DType::kU64: detail::convert_all<uint64_t>(s, n, out); break;
    case DType::kI64: detail::convert_all<int64_t>(s, n, out); break;
    case DType::kF32: detail::convert_all<float>(s, n, out); break;
    case DType::kF64: detail::convert_all<double>(s, n, out); break;
    default: throw InputError("array of dtype " + dtype_descr(dtype) + " cannot be read as numbers");
  }
  return out;
}

}  // namespace hocc
