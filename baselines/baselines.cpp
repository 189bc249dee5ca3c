#include "baselines/baselines.h"

#include <mutex>

#include "baselines/bevdet.h"
#include "baselines/bevfusion.h"
#include "baselines/fbocc.h"
#include "baselines/references.h"

namespace hocc::baselines {

void register_baselines() {
  static std::once_flag once;
  std::call_once(once, [] {
    register_bevdet();
    register_bevfusion();
    register_fbocc();
    register_references();
  });
}

}  // namespace hocc::baselines
