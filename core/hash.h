// A stable text hash for cache keys and identities (the same on every machine and build).
#pragma once

#include <string>

namespace hocc {

/// 64-bit FNV-1a of `s` as 16 hex digits (callers may keep a prefix, e.g. 12 for folder names).
std::string fnv1a_hex(const std::string& s);

}  // namespace hocc
