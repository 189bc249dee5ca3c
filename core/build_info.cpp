#include "core/build_info.h"

#include "hocc_build_info.h"

namespace hocc {

std::string hocc_commit() { return HOCC_GIT_COMMIT; }
std::string simulator_version() { return HOCC_SIM_SOURCE_HASH; }

}  // namespace hocc
