#include "models/common.h"

#include <dlfcn.h>
#include <malloc.h>

#include <cstdlib>
#include <string>
#include <thread>

#include "core/config.h"
#include "core/parallel.h"
#include "core/runtime.h"

namespace hocc::models {

void install_runtime() {
  torch::set_num_threads(default_threads());
  // Training must give the same bytes for a config and seed. Without this, the backward of
  // advanced indexing (index_put_ with accumulate) adds with parallel float atomics on CPU: two
  // trainings of 12 steps, four run side by side on the 2 cores, gave four different weight files
  // (measured); with it, the same file, at no measured cost (4.5 s for those 12 steps either way).
  at::globalContext().setDeterministicAlgorithms(true, false);
  // Large tensors (a [K, X, Y, Z] logits volume is 54 MB) are above glibc's mmap threshold: each
  // one is mapped and unmapped again, and every page of it faults on first touch (a painted quick
  // training reached 160k minor faults per step; docs/TRAINING.md, Speed). Every block is served
  // from the heap, and the heap is never trimmed: a step's peak lies more than 1 GB above what
  // stays allocated between steps, so any trim threshold below that gave the pages back and
  // faulted them in again on the next step (6 brk calls per step, a fifth of the step's time in
  // the page-fault handler of this VM, measured with perf). The process keeps its peak.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, -1);
  // Subnormal floats take a slow microcode path on x86; weights and gradients that decay towards
  // zero during training would otherwise slow the steps down as training goes on.
  at::globalContext().setFlushDenormal(true);
  // One OpenBLAS thread under torch's intra-op pool: no second pool competing for the 2 cores
  // (those 12 steps took 4.7 s instead of 5.8 s). Looked up at run time because libtorch reaches
  // BLAS through the libblas.so.3 alternative, which may not be OpenBLAS.
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
}

namespace {
// Always linked with hocc_models (this TU defines count_parameters etc.), so init_runtime() in any
// binary using the networks sets the torch thread count.
const bool kHookInstalled = [] {
  hocc::set_torch_runtime_hook(&install_runtime);
  return true;
}();
}  // namespace

MacCounter& MacCounter::get() {
  static MacCounter c;
  (void)kHookInstalled;
  return c;
}

void MacCounter::add(int64_t macs) {
  if (!enabled_) return;
  if (!macs_.count(current)) order_.push_back(current);
  macs_[current] += macs;
}

MacScope::MacScope(const std::string& block) : saved_(MacCounter::get().current) { MacCounter::get().current = block; }
MacScope::~MacScope() { MacCounter::get().current = saved_; }

torch::Tensor counted(torch::nn::Conv2d& m, const torch::Tensor& x) {
  torch::Tensor y = m->forward(x);
  auto& c = MacCounter::get();
  if (c.enabled()) {
    const auto& o = m->options;
    int64_t k = 1;
    for (auto v : *o.kernel_size()) k *= v;
    c.add(y.numel() * (o.in_channels() / o.groups()) * k);
  }
  return y;
}

torch::Tensor counted(torch::nn::ConvTranspose2d& m, const torch::Tensor& x) {
  torch::Tensor y = m->forward(x);
  auto& c = MacCounter::get();
  if (c.enabled()) {
    const auto& o = m->options;
    int64_t k = 1;
    for (auto v : *o.kernel_size()) k *= v;
    // Every input element is multiplied into k * out/groups outputs.
    c.add(x.numel() * (o.out_channels() / o.groups()) * k);
  }
  return y;
}

torch::Tensor counted(torch::nn::Linear& m, const torch::Tensor& x) {
  torch::Tensor y = m->forward(x);
  auto& c = MacCounter::get();
  if (c.enabled()) c.add(y.numel() * m->options.in_features());
  return y;
}

ConvBNActImpl::ConvBNActImpl(int64_t in, int64_t out, int64_t k, int64_t stride, bool relu_, double bn_eps,
                             double bn_momentum)
    : relu(relu_) {
  conv = register_module(
      "conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, k).stride(stride).padding(k / 2).bias(false)));
  bn =
      register_module("bn", torch::nn::BatchNorm2d(torch::nn::BatchNormOptions(out).eps(bn_eps).momentum(bn_momentum)));
}

torch::Tensor ConvBNActImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = bn->forward(counted(conv, x));
  return relu ? torch::relu(y) : y;
}

int64_t count_parameters(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters(true)) n += p.numel();
  return n;
}

std::vector<int64_t> get_int_list(const ConfigNode& node, const std::string& key) {
  return node.get<std::vector<int64_t>>(key);
}

std::vector<double> get_double_list(const ConfigNode& node, const std::string& key) {
  return node.get<std::vector<double>>(key);
}

int64_t get_int_in(const ConfigNode& node, const std::string& key, int64_t fallback, int64_t lo, int64_t hi) {
  int64_t v = node.get<int64_t>(key, fallback);
  if (v < lo || v > hi)
    node.fail_key(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                           std::to_string(v));
  return v;
}

std::string get_choice(const ConfigNode& node, const std::string& key, const std::string& fallback,
                       const std::vector<std::string>& allowed) {
  std::string v = node.get<std::string>(key, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
  node.fail_key(key, "expected one of " + list + ", got '" + v + "'");
}

}  // namespace hocc::models
