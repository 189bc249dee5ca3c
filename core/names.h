// Names that become file or folder names (clips, frames, cameras, runs, ablations): one rule, so
// that a name read from data or a config can never point outside its folder (no '/', no "..", no
// leading '.'), and is the same on every file system.
#pragma once

#include <string>
#include <vector>

namespace hocc {

/// The rule, for error messages: "1-64 letters, digits, '_', '-' or '.', not starting with '.'".
extern const char* const kSafeNameRule;

/// True if `name` follows kSafeNameRule.
bool is_safe_name(const std::string& name);

/// The name of `known` nearest to a mistyped `word` (edit distance, at most a third of its length
/// and at least 1), for "did you mean" in error messages; "" when none is that near.
std::string closest_name(const std::string& word, const std::vector<std::string>& known);

}  // namespace hocc
