#include "core/sim/partner.h"

#include <algorithm>

#include "core/sim/drive.h"

namespace rodcarry {

namespace {
BodyState body_at(const float* o) {
  BodyState b;
  b.pose = {double(o[0]), double(o[1]), double(o[2])};
  b.vx = o[3], b.vy = o[4], b.omega = o[5];
  return b;
}
}  // namespace

ScriptedController& ScriptedPolicy::controller(int slot) {
  if (slot >= int(controllers_.size()))
    controllers_.resize(size_t(slot) + 1, ScriptedController(task_));
  return controllers_[size_t(slot)];
}

void ScriptedPolicy::begin(int slot) { controller(slot).reset(); }

void ScriptedPolicy::act(const float* obs, int n, Rng*, Decision* out) {
  for (int e = 0; e < n; ++e) {
    // Robot 1's observation: itself, the rod, robot 2.
    const float* o = obs + size_t(e) * 2 * kObsSize;
    WorldState s;
    s.robots[0] = body_at(o);
    s.rod = body_at(o + 6);
    s.robots[1] = body_at(o + 12);
    const int slot = e < int(slots_.size()) ? slots_[size_t(e)] : e;
    out[e].actions = controller(slot).act(s);
    out[e].max_q = {0, 0};
  }
}

PairPolicy::PairPolicy(std::unique_ptr<Policy> first, std::unique_ptr<Policy> second,
                       std::array<double, 2> epsilon)
    : first_(std::move(first)), second_(std::move(second)), epsilon_(epsilon) {}

std::string PairPolicy::name() const { return first_->name() + " × " + second_->name(); }

bool PairPolicy::has_q() const {
  return first_->has_q() && second_->has_q() && first_->controllers() == 2 &&
         second_->controllers() == 2;
}

void PairPolicy::act(const float* obs, int n, Rng* rngs, Decision* out) {
  a_.assign(size_t(n), Decision{});
  b_.assign(size_t(n), Decision{});
  first_->act(obs, n, rngs, a_.data());
  second_->act(obs, n, rngs, b_.data());
  for (int e = 0; e < n; ++e) {
    out[e].actions = {a_[size_t(e)].actions[0], b_[size_t(e)].actions[1]};
    out[e].max_q = {a_[size_t(e)].max_q[0], b_[size_t(e)].max_q[1]};
    for (int r = 0; r < 2; ++r)
      if (epsilon_[size_t(r)] > 0 && rngs[e].uniform() < epsilon_[size_t(r)])
        out[e].actions[size_t(r)] = rngs[e].below(kActions);
  }
}

std::unique_ptr<Policy> PairPolicy::clone() const {
  return std::make_unique<PairPolicy>(first_->clone(), second_->clone(), epsilon_);
}

void PairPolicy::begin(int slot) {
  first_->begin(slot);
  second_->begin(slot);
}

void PairPolicy::at(const int* slots, int n) {
  first_->at(slots, n);
  second_->at(slots, n);
}

}  // namespace rodcarry
