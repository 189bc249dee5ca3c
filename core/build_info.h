// What this hocc was built from (cmake/build_info.cmake writes it at every build).
#pragma once

#include <string>

namespace hocc {

/// The git commit of the source tree, with "-dirty" when tracked files differed from it, or
/// "unknown" outside a git checkout.
std::string hocc_commit();
/// A hash of the simulator's sources (data/sim/*.cpp, *.h): two builds with the same value
/// simulate the same data from the same config. Recorded in a simulated dataset's provenance.
std::string simulator_version();

}  // namespace hocc
