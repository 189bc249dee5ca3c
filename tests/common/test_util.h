// Helpers shared by the tests of every module (the include root tests/ is on each test's path).
#pragma once

#include <functional>
#include <string>

#include "core/error.h"

namespace hocc::test {

/// The message of the InputError that f throws, or "(no error)" when it throws none (so that a
/// search for the expected words fails). Other exceptions propagate and fail the test.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace hocc::test
