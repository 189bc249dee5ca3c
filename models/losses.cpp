#include "models/losses.h"

#include "core/config.h"

namespace hocc::models {

namespace {

// -log(x) with F.binary_cross_entropy's clamp of log at -100.
torch::Tensor nlog(const torch::Tensor& x) { return -torch::clamp_min(torch::log(x), -100.0); }

struct Valid {
  torch::Tensor x, y;
};
Valid select_valid(const torch::Tensor& x, const torch::Tensor& labels, int64_t ignore_id) {
  torch::Tensor y = labels.reshape(-1).to(torch::kLong);
  torch::Tensor m = y != ignore_id;
  torch::Tensor idx = m.nonzero().view(-1);
  return {x.index_select(0, idx), y.index_select(0, idx)};
}

}  // namespace

torch::Tensor focal_loss(const torch::Tensor& logits, const torch::Tensor& labels, int64_t ignore_id, double alpha,
                         double gamma, const torch::Tensor& class_weights) {
  auto [z, y] = select_valid(logits, labels, ignore_id);
  if (y.numel() == 0) return logits.sum() * 0;
  const int64_t K = z.size(1);
  torch::Tensor t = torch::one_hot(y, K).to(z.scalar_type());
  torch::Tensor p = torch::sigmoid(z);
  torch::Tensor pt = p * t + (1 - p) * (1 - t);
  torch::Tensor at = alpha * t + (1 - alpha) * (1 - t);
  torch::Tensor bce = torch::binary_cross_entropy_with_logits(z, t, {}, {}, at::Reduction::None);
  torch::Tensor fl = bce * at * torch::pow(1 - pt, gamma);
  if (class_weights.defined()) fl = fl * class_weights.to(fl.scalar_type()).view({1, K});
  return fl.sum() / double(y.size(0));
}

torch::Tensor lovasz_softmax(const torch::Tensor& probs, const torch::Tensor& labels, int64_t ignore_id) {
  auto [p, y] = select_valid(probs, labels, ignore_id);
  torch::Tensor total = probs.sum() * 0;
  int64_t count = 0;
  const int64_t K = p.size(1);
  for (int64_t c = 0; c < K; ++c) {
    torch::Tensor fg = (y == c).to(p.scalar_type());
    if (fg.sum().item<double>() == 0) continue;
    torch::Tensor err = (fg - p.select(1, c)).abs();
    torch::Tensor perm = std::get<1>(torch::sort(err.detach(), /*dim=*/0, /*descending=*/true));
    torch::Tensor err_sorted = err.index_select(0, perm);
    torch::Tensor gt = fg.index_select(0, perm);
    // lovasz_grad: the Jaccard loss increments along the sorted errors (constants).
    torch::Tensor G = gt.sum();
    torch::Tensor inter = G - gt.cumsum(0);
    torch::Tensor uni = G + (1 - gt).cumsum(0);
    torch::Tensor J = 1 - inter / uni;
    torch::Tensor grad = torch::cat({J.slice(0, 0, 1), J.slice(0, 1) - J.slice(0, 0, -1)});
    total = total + torch::dot(err_sorted, grad);
    ++count;
  }
  return count ? total / double(count) : total;
}

torch::Tensor geo_scal_loss(const torch::Tensor& probs, const torch::Tensor& labels, int64_t empty_id,
                            int64_t ignore_id) {
  auto [p, y] = select_valid(probs, labels, ignore_id);
  torch::Tensor loss = probs.sum() * 0;
  if (y.numel() == 0) return loss;
  torch::Tensor p_e = p.select(1, empty_id);
  torch::Tensor p_ne = 1 - p_e;
  torch::Tensor t_ne = (y != empty_id).to(p.scalar_type());
  torch::Tensor inter = (t_ne * p_ne).sum();
  const double n_ne = t_ne.sum().item<double>(), n_e = double(y.size(0)) - n_ne;
  if (p_ne.sum().item<double>() > 0) loss = loss + nlog(inter / p_ne.sum());
  if (n_ne > 0) loss = loss + nlog(inter / n_ne);
  if (n_e > 0) loss = loss + nlog(((1 - t_ne) * p_e).sum() / n_e);
  return loss;
}

torch::Tensor sem_scal_loss(const torch::Tensor& probs, const torch::Tensor& labels,
                            const std::vector<int64_t>& classes, int64_t ignore_id) {
  auto [p, y] = select_valid(probs, labels, ignore_id);
  torch::Tensor loss = probs.sum() * 0;
  int64_t count = 0;
  for (int64_t i : classes) {
    torch::Tensor t = (y == i).to(p.scalar_type());
    const double nt = t.sum().item<double>();
    if (nt == 0) continue;
    ++count;
    torch::Tensor pi = p.select(1, i);
    torch::Tensor nom = (pi * t).sum();
    if (pi.sum().item<double>() > 0) loss = loss + nlog(nom / pi.sum());
    loss = loss + nlog(nom / nt);
    const double nneg = double(y.size(0)) - nt;
    if (nneg > 0) loss = loss + nlog(((1 - pi) * (1 - t)).sum() / nneg);
  }
  return count ? loss / double(count) : loss;
}

LossConfig LossConfig::from_config(const ConfigNode& node) {
  LossConfig c;
  for (auto [key, dst] : {std::pair<const char*, double*>{"focal", &c.focal},
                          {"lovasz", &c.lovasz},
                          {"sem_scal", &c.sem_scal},
                          {"geo_scal", &c.geo_scal}}) {
    *dst = node.get<double>(key, *dst);
    if (*dst < 0) node.fail_key(key, "loss weights must be >= 0");
  }
  c.focal_alpha = node.get<double>("focal_alpha", c.focal_alpha);
  if (c.focal_alpha < 0 || c.focal_alpha > 1) node.fail_key("focal_alpha", "expected a value in [0, 1]");
  c.focal_gamma = node.get<double>("focal_gamma", c.focal_gamma);
  if (c.focal_gamma < 0) node.fail_key("focal_gamma", "expected a value >= 0");
  c.sem_scal_include_empty = node.get<bool>("sem_scal_include_empty", c.sem_scal_include_empty);
  node.finish();
  return c;
}

LossTerms occupancy_loss(const torch::Tensor& logits, const torch::Tensor& labels, const LossConfig& cfg,
                         int64_t empty_id, int64_t ignore_id) {
  const int64_t K = logits.size(1);
  torch::Tensor z = logits.movedim(1, -1).reshape({-1, K});
  torch::Tensor y = labels.reshape(-1).to(torch::kLong);
  TORCH_CHECK(z.size(0) == y.size(0), "occupancy_loss: logits and labels cover different voxels");
  torch::Tensor p = torch::softmax(z, 1);
  std::vector<int64_t> classes;
  for (int64_t k = 0; k < K; ++k)
    if (k != empty_id || cfg.sem_scal_include_empty) classes.push_back(k);
  LossTerms t;
  torch::Tensor zero = z.sum() * 0;
  t.focal = cfg.focal > 0 ? focal_loss(z, y, ignore_id, cfg.focal_alpha, cfg.focal_gamma) : zero;
  t.lovasz = cfg.lovasz > 0 ? lovasz_softmax(p, y, ignore_id) : zero;
  t.sem_scal = cfg.sem_scal > 0 ? sem_scal_loss(p, y, classes, ignore_id) : zero;
  t.geo_scal = cfg.geo_scal > 0 ? geo_scal_loss(p, y, empty_id, ignore_id) : zero;
  t.total = cfg.focal * t.focal + cfg.lovasz * t.lovasz + cfg.sem_scal * t.sem_scal + cfg.geo_scal * t.geo_scal;
  return t;
}

}  // namespace hocc::models
