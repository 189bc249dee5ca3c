// Names that become file or folder names (clips, frames, cameras, runs, ablations): one rule, so
// that a name read from data or a config can never point outside its folder (no '/', no "..", no
// leading '.'), and is the same on every file system.
#pragma once

#include <string>

namespace hocc {

/// The rule, for error messages: "1-64 letters, digits, '_', '-' or '.', not starting with '.'".
extern const char* const kSafeNameRule;

/// True if `name` follows kSafeNameRule.
bool is_safe_name(const std::string& name);

}  // namespace hocc
