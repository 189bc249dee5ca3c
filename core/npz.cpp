#include "core/npz.h"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/atomic_file.h"

namespace fs = std::filesystem;

namespace hocc {

size_t dtype_size(DType t) {
  switch (t) {
    case DType::kBool:
    case DType::kU8:
    case DType::kI8: return 1;
    case DType::kU16:
    case DType::kI16:
    case DType::kF16: return 2;
    case DType::kU32:
    case DType::kI32:
    case DType::kF32:
    case DType::kUnicode: return 4;
    case DType::kU64:
    case DType::kI64:
    case DType::kF64: return 8;
  }
  return 1;
}

std::string dtype_descr(DType t) {
  switch (t) {
    case DType::kBool: return "|b1";
    case DType::kU8: return "|u1";
    case DType::kI8: return "|i1";
    case DType::kU16: return "<u2";
    case DType::kI16: return "<i2";
    case DType::kF16: return "<f2";
    case DType::kU32: return "<u4";
    case DType::kI32: return "<i4";
    case DType::kF32: return "<f4";
    case DType::kU64: return "<u8";
    case DType::kI64: return "<i8";
    case DType::kF64: return "<f8";
    case DType::kUnicode: return "<U";
  }
  return "?";
}

size_t NpyArray::num_elements() const {
  return std::accumulate(shape.begin(), shape.end(), size_t{1}, std::multiplies<size_t>());
}

std::string NpyArray::shape_string() const {
  std::ostringstream s;
  s << '(';
  for (size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
  if (shape.size() == 1) s << ',';
  s << ')';
  return s.str();
}

void NpyArray::check_type(DType t) const {
  if (t != dtype) throw InputError("array has dtype " + dtype_descr(dtype) + ", expected " + dtype_descr(t));
}

std::vector<std::string> NpyArray::to_strings() const {
  if (dtype != DType::kUnicode) throw InputError("array is not a unicode string array");
  const size_t n = num_elements(), chars = item_size / 4;
  std::vector<std::string> out(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < chars; ++c) {
      uint32_t cp;
      std::memcpy(&cp, bytes.data() + i * item_size + c * 4, 4);
      if (cp == 0) break;
      out[i].push_back(cp < 128 ? static_cast<char>(cp) : '?');
    }
  }
  return out;
}

namespace {

DType parse_descr(const std::string& d, size_t& item_size, const std::string& where) {
  if (d.size() < 3) throw InputError(where + ": unsupported dtype '" + d + "'");
  const char order = d[0], kind = d[1];
  const std::string width = d.substr(2);
  if (order == '>' && width != "1") throw InputError(where + ": big-endian dtype '" + d + "' is not supported");
  int w = 0;
  try {
    w = std::stoi(width);
  } catch (...) {
    throw InputError(where + ": unsupported dtype '" + d + "'");
  }
  item_size = static_cast<size_t>(w);
  switch (kind) {
    case 'b':
      if (w == 1) return DType::kBool;
      break;
    case 'u':
      if (w == 1) return DType::kU8;
      if (w == 2) return DType::kU16;
      if (w == 4) return DType::kU32;
      if (w == 8) return DType::kU64;
      break;
    case 'i':
      if (w == 1) return DType::kI8;
      if (w == 2) return DType::kI16;
      if (w == 4) return DType::kI32;
      if (w == 8) return DType::kI64;
      break;
    case 'f':
      if (w == 2) return DType::kF16;
      if (w == 4) return DType::kF32;
      if (w == 8) return DType::kF64;
      break;
    case 'U': item_size = 4 * static_cast<size_t>(w); return DType::kUnicode;
    default: break;
  }
  throw InputError(where + ": unsupported dtype '" + d + "'");
}

// Value of a key in numpy's header dict: "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }".
std::string header_value(const std::string& h, const std::string& key, const std::string& where) {
  const std::string k = "'" + key + "'";
  size_t p = h.find(k);
  if (p == std::string::npos) throw InputError(where + ": NPY header has no '" + key + "'");
  p = h.find(':', p + k.size());
  if (p == std::string::npos) throw InputError(where + ": malformed NPY header");
  ++p;
  while (p < h.size() && std::isspace(static_cast<unsigned char>(h[p]))) ++p;
  if (p >= h.size()) throw InputError(where + ": malformed NPY header");
  size_t e;
  if (h[p] == '\'') {
    e = h.find('\'', p + 1);
    if (e == std::string::npos) throw InputError(where + ": malformed NPY header");
    return h.substr(p + 1, e - p - 1);
  }
  if (h[p] == '(') {
    e = h.find(')', p);
    if (e == std::string::npos) throw InputError(where + ": malformed NPY header");
    return h.substr(p, e - p + 1);
  }
  e = h.find_first_of(",}", p);
  return h.substr(p, e - p);
}

void to_c_order(NpyArray& a) {
  // Fortran order: the first index varies fastest. Transpose element-wise into C order.
  const size_t n = a.num_elements(), nd = a.shape.size(), is = a.item_size;
  if (nd < 2 || n == 0) return;
  std::vector<uint8_t> out(a.bytes.size());
  std::vector<size_t> idx(nd, 0);
  for (size_t f = 0; f < n; ++f) {
    size_t c = 0;
    for (size_t d = 0; d < nd; ++d) c = c * a.shape[d] + idx[d];
    std::memcpy(out.data() + c * is, a.bytes.data() + f * is, is);
    for (size_t d = 0; d < nd; ++d) {  // increment, first axis fastest
      if (++idx[d] < a.shape[d]) break;
      idx[d] = 0;
    }
  }
  a.bytes.swap(out);
}

// libzip's text for an error code of zip_open (it takes the code, not a zip_t).
std::string open_error(int code) {
  zip_error_t ze;
  zip_error_init_with_code(&ze, code);
  std::string msg = zip_error_strerror(&ze);
  zip_error_fini(&ze);
  return msg;
}

}  // namespace

NpyArray parse_npy(const uint8_t* data, size_t size, const std::string& where) {
  static const char kMagic[] = "\x93NUMPY";
  if (size < 10 || std::memcmp(data, kMagic, 6) != 0) throw InputError(where + ": not an NPY array (bad magic)");
  const int major = data[6];
  size_t header_len, offset;
  if (major == 1) {
    header_len = data[8] | (data[9] << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) throw InputError(where + ": truncated NPY header");
    header_len = data[8] | (data[9] << 8) | (size_t(data[10]) << 16) | (size_t(data[11]) << 24);
    offset = 12;
  } else {
    throw InputError(where + ": unsupported NPY version " + std::to_string(major));
  }
  if (offset + header_len > size) throw InputError(where + ": truncated NPY header");
  const std::string h(reinterpret_cast<const char*>(data + offset), header_len);
  NpyArray a;
  a.dtype = parse_descr(header_value(h, "descr", where), a.item_size, where);
  const std::string fo = header_value(h, "fortran_order", where);
  const bool fortran = fo.find("True") != std::string::npos;
  const std::string sh = header_value(h, "shape", where);
  std::string num;
  for (char ch : sh) {
    if (std::isdigit(static_cast<unsigned char>(ch))) num.push_back(ch);
    else if (!num.empty()) {
      a.shape.push_back(std::stoull(num));
      num.clear();
    }
  }
  const size_t body = a.num_elements() * a.item_size;
  const size_t start = offset + header_len;
  if (size - start < body)
    throw InputError(where + ": truncated NPY data (" + std::to_string(size - start) + " of " + std::to_string(body) +
                     " bytes for shape " + a.shape_string() + ")");
  a.bytes.assign(data + start, data + start + body);
  if (fortran) to_c_order(a);
  return a;
}

std::string serialize_npy(const NpyArray& a) {
  std::string descr = dtype_descr(a.dtype);
  if (a.dtype == DType::kUnicode) descr += std::to_string(a.item_size / 4);
  std::string h = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + a.shape_string() + ", }";
  // numpy pads magic(6)+version(2)+len(2)+header+'\n' to a multiple of 64 with spaces.
  const size_t total = 10 + h.size() + 1;
  h.append((64 - total % 64) % 64, ' ');
  h.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>(h.size() & 0xff));
  out.push_back(static_cast<char>((h.size() >> 8) & 0xff));
  out += h;
  out.append(reinterpret_cast<const char*>(a.bytes.data()), a.bytes.size());
  return out;
}

NpyArray read_npy(const fs::path& path) {
  const std::string bytes = read_file(path);
  return parse_npy(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), path.string());
}

void write_npy(const fs::path& path, const NpyArray& a) { write_file_atomically(path, serialize_npy(a)); }

Npz read_npz(const fs::path& path) {
  const std::string where = path.string();
  if (!fs::exists(path)) throw InputError(where + ": file not found");
  int err = 0;
  std::unique_ptr<zip_t, decltype(&zip_discard)> z(zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &err),
                                                   &zip_discard);
  if (!z) throw InputError(where + ": not a readable NPZ (zip) file: " + open_error(err) + " (truncated or corrupt?)");
  Npz out;
  const zip_int64_t n = zip_get_num_entries(z.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    if (zip_stat_index(z.get(), i, 0, &st) != 0) throw InputError(where + ": cannot read zip entry");
    std::string name = st.name;
    const std::string member = where + "[" + name + "]";
    std::unique_ptr<zip_file_t, decltype(&zip_fclose)> f(zip_fopen_index(z.get(), i, 0), &zip_fclose);
    if (!f) throw InputError(member + ": cannot open member: " + zip_strerror(z.get()));
    std::vector<uint8_t> buf(st.size);
    zip_int64_t got = 0;
    while (static_cast<zip_uint64_t>(got) < st.size) {
      const zip_int64_t r = zip_fread(f.get(), buf.data() + got, st.size - got);
      if (r <= 0) throw InputError(member + ": truncated or corrupt member");
      got += r;
    }
    if (name.size() > 4 && name.substr(name.size() - 4) == ".npy") name.resize(name.size() - 4);
    out.emplace(name, parse_npy(buf.data(), buf.size(), member));
  }
  return out;
}

void write_npz(const fs::path& path, const Npz& arrays, bool compress) {
  write_atomically(path, [&](const fs::path& tmp) {
    int err = 0;
    zip_t* z = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    if (!z) throw InputError(path.string() + ": cannot create zip file (" + open_error(err) + ")");
    // The serialised members must outlive zip_close, which is when libzip reads them.
    std::vector<std::string> payloads;
    payloads.reserve(arrays.size());
    try {
      for (const auto& [key, arr] : arrays) {
        payloads.push_back(serialize_npy(arr));
        const std::string& p = payloads.back();
        zip_source_t* src = zip_source_buffer(z, p.data(), p.size(), 0);
        if (!src) throw InputError(path.string() + ": zip_source_buffer failed");
        const zip_int64_t idx = zip_file_add(z, (key + ".npy").c_str(), src, ZIP_FL_ENC_UTF_8);
        if (idx < 0) {
          zip_source_free(src);
          throw InputError(path.string() + ": cannot add " + key);
        }
        zip_set_file_compression(z, idx, compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, compress ? 6 : 0);
        // Fixed timestamp (1980-01-01) so that the same arrays give the same bytes.
        zip_file_set_dostime(z, idx, 0, (0 << 9) | (1 << 5) | 1, 0);
      }
    } catch (...) {
      zip_discard(z);
      throw;
    }
    if (zip_close(z) != 0) {
      std::string msg = zip_strerror(z);
      zip_discard(z);
      throw InputError(path.string() + ": writing zip failed: " + msg);
    }
  });
}

const NpyArray& npz_get(const Npz& npz, const std::string& key, const std::string& where, DType dtype,
                        const std::vector<size_t>& shape) {
  auto it = npz.find(key);
  if (it == npz.end()) throw InputError(where + ": missing array '" + key + "'");
  const NpyArray& a = it->second;
  if (a.dtype != dtype)
    throw InputError(where + ": array '" + key + "' has dtype " + dtype_descr(a.dtype) + ", expected " +
                     dtype_descr(dtype));
  if (!shape.empty() && a.shape != shape) {
    NpyArray want;
    want.shape = shape;
    throw InputError(where + ": array '" + key + "' has shape " + a.shape_string() + ", expected " +
                     want.shape_string());
  }
  return a;
}

}  // namespace hocc
