#include "core/learn/dqn.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <optional>

namespace rodcarry {

namespace {
torch::Tensor rows(const std::vector<float>& v, int n, int width) {
  return torch::from_blob(const_cast<float*>(v.data()), {n, width}, torch::kFloat32);
}
}  // namespace

void pin_blas_threads() {
  using SetThreads = void (*)(int);
  static const auto set =
      reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set) set(1);
}

std::string blas_kernel() {
  using CoreName = char* (*)();
  static const auto name = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  const char* core = name ? name() : nullptr;
  if (!core) return "a BLAS other than OpenBLAS";
  std::string kernel = std::string("OpenBLAS ") + core;
  // The variable as it is now (OpenBLAS read it when it loaded), so a name
  // OpenBLAS did not take (it then looks at the CPU itself) reads beside the
  // core it chose.
  if (const char* forced = std::getenv("OPENBLAS_CORETYPE"); forced && *forced) {
    std::string value;
    for (const char* c = forced; *c && value.size() < 32; ++c)
      value += std::isprint(static_cast<unsigned char>(*c)) ? *c : '?';
    kernel += " (OPENBLAS_CORETYPE=" + value + ")";
  }
  return kernel;
}

void copy_parameters(QNetwork& from, QNetwork& to) {
  torch::NoGradGuard no_grad;
  auto src = from->parameters(), dst = to->parameters();
  for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

DoubleDqn::DoubleDqn(const DqnConfig& config, uint64_t seed) : cfg_(config) {
  // The seed fixes the online network's first weights; the target and the
  // average start as copies of it.
  auto network = [&](std::optional<uint64_t> s) {
    return make_network(cfg_.obs_size, cfg_.actions, cfg_.hidden, cfg_.input, cfg_.head, s);
  };
  online_ = network(seed);
  target_ = network(std::nullopt);
  copy_parameters(online_, target_);
  for (auto& p : target_->parameters()) p.set_requires_grad(false);
  if (cfg_.average_tau > 0) {
    average_ = network(std::nullopt);
    copy_parameters(online_, average_);
    for (auto& p : average_->parameters()) p.set_requires_grad(false);
  }
  opt_ = std::make_unique<torch::optim::Adam>(online_->parameters(),
                                              torch::optim::AdamOptions(cfg_.lr));
}

void DoubleDqn::sync_target() { copy_parameters(online_, target_); }

void DoubleDqn::set_lr(double lr) {
  for (auto& group : opt_->param_groups())
    static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

torch::Tensor DoubleDqn::td_target(const TransitionBatch& b) {
  torch::NoGradGuard no_grad;
  const torch::Tensor next = rows(b.next_obs, b.size, cfg_.obs_size);
  const torch::Tensor best = online_->forward(next).argmax(1, /*keepdim=*/true);  // Double DQN
  const torch::Tensor q_next = target_->forward(next).gather(1, best).squeeze(1);
  const torch::Tensor reward = torch::from_blob(const_cast<float*>(b.reward.data()), {b.size});
  const torch::Tensor discount = torch::from_blob(const_cast<float*>(b.discount.data()), {b.size});
  return reward + discount * q_next;
}

float DoubleDqn::update(const TransitionBatch& b) {
  const torch::Tensor y = td_target(b);
  const torch::Tensor obs = rows(b.obs, b.size, cfg_.obs_size);
  const torch::Tensor action =
      torch::from_blob(const_cast<int64_t*>(b.action.data()), {b.size, 1}, torch::kInt64);
  const torch::Tensor q = online_->forward(obs).gather(1, action).squeeze(1);
  torch::Tensor loss;
  if (b.weight.empty()) {
    loss = cfg_.loss == Loss::Mse ? torch::mse_loss(q, y) : torch::smooth_l1_loss(q, y);
  } else {
    // A prioritized batch: each sample's loss weighted, and its |TD error| kept for new priorities.
    const torch::Tensor w = torch::from_blob(const_cast<float*>(b.weight.data()), {b.size});
    const torch::Tensor each = cfg_.loss == Loss::Mse
                                   ? torch::mse_loss(q, y, at::Reduction::None)
                                   : torch::smooth_l1_loss(q, y, at::Reduction::None);
    loss = (w * each).mean();
    const torch::Tensor err = (q.detach() - y).abs().contiguous();
    td_errors_.assign(err.data_ptr<float>(), err.data_ptr<float>() + b.size);
  }
  opt_->zero_grad();
  loss.backward();
  if (cfg_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(online_->parameters(), cfg_.grad_clip);
  opt_->step();
  ++updates_;
  if (cfg_.target == TargetUpdate::Polyak) {
    torch::NoGradGuard no_grad;
    auto src = online_->parameters(), dst = target_->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(1 - cfg_.tau).add_(src[i], cfg_.tau);
  } else if (updates_ % cfg_.target_period == 0) {
    sync_target();
  }
  if (cfg_.average_tau > 0) {
    torch::NoGradGuard no_grad;
    const double f = std::max(cfg_.average_tau, 1.0 / double(updates_));
    auto src = online_->parameters(), dst = average_->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(1 - f).add_(src[i], f);
  }
  return loss.item<float>();
}

void DoubleDqn::q_values(const float* obs, int n, float* out) {
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::from_blob(const_cast<float*>(obs), {n, cfg_.obs_size});
  const torch::Tensor q = online_->forward(x).contiguous();
  std::memcpy(out, q.data_ptr<float>(), sizeof(float) * size_t(n) * cfg_.actions);
}

}  // namespace rodcarry
