#include "core/learn/trainer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/learn/worker.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/mirror.h"
#include "core/sim/shaping.h"
#include "core/sim/starts.h"

namespace rodcarry {

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

double Trainer::seconds() const { return clock_.seconds(); }

namespace {
// Waits for the helper thread's job when the scope is left early (the
// caller's share threw), so that the job never outlives what it uses.
class HelperJob {
 public:
  explicit HelperJob(Worker* helper) : helper_(helper) {}
  HelperJob(const HelperJob&) = delete;
  HelperJob& operator=(const HelperJob&) = delete;
  ~HelperJob() {
    if (helper_) try {
        helper_->wait();
      } catch (...) {  // the caller's own error is the one that travels
      }
  }
  // Waits for the job; rethrows what it threw.
  void wait() {
    Worker* h = helper_;
    helper_ = nullptr;
    if (h) h->wait();
  }

 private:
  Worker* helper_;
};

// Calls f(k) for k = 0 … n − 1. With a helper thread (and n ≥ 2) the odd k
// run on it beside the even ones on the caller; f's calls must be independent.
template <class F>
void split_over_threads(Worker* helper, size_t n, const F& f) {
  const bool parallel = helper && n >= 2;
  if (parallel)
    helper->run([&] {
      for (size_t k = 1; k < n; k += 2) f(k);
    });
  HelperJob job(parallel ? helper : nullptr);
  for (size_t k = 0; k < n; k += parallel ? 2 : 1) f(k);
  job.wait();
}
}  // namespace

double linear_schedule(const TrainConfig& c, int64_t episode) {
  if (episode < c.warmup_episodes) return 1.0;
  const double t = std::min(1.0, double(episode - c.warmup_episodes) / c.eps_decay_episodes);
  return c.eps_start + t * (c.eps_end - c.eps_start);
}

namespace {
constexpr const char* kResumable[] = {
    "train.steps",        "train.episodes",        "train.checkpoint_every",
    "train.select_every", "train.select_trials",   "train.torch_threads",
    "train.save_memory",  "train.learner_threads", "train.ensemble_lag"};
}  // namespace

bool resume_may_change(const std::string& key) {
  for (const char* k : kResumable)
    if (key == k) return true;
  return false;
}

std::string resumable_keys() {
  std::string out;
  for (const char* k : kResumable) out += (out.empty() ? "" : ", ") + std::string(k);
  return out;
}

Trainer::Trainer(const Config& config, uint64_t seed)
    : cfg_(resolved(config)), seed_(seed), layout_(config.train.algo), rng_(seed, 0x7a11) {
  const TrainConfig& t = cfg_.train;
  pin_blas_threads();
  torch::set_num_threads(t.torch_threads);
  vec_ = std::make_unique<VecEnv>(cfg_.task, t.num_envs, seed, start_sampler());
  DqnConfig d;
  d.actions = layout_.actions();
  d.input = t.input;
  d.head = t.head;
  d.hidden = t.hidden;
  d.lr = t.lr;
  d.loss = t.loss;
  d.target = t.target;
  d.tau = t.tau;
  d.target_period = t.target_period;
  // One update per learner every update_every interactions.
  d.average_tau =
      t.average_over > 0 ? std::min(1.0, double(update_period(t)) / double(t.average_over)) : 0.0;
  // train.ensemble networks per memory, ensemble member by member (the
  // order of a model file's networks): learner l learns from memory
  // l % networks() and acts for that network's controllers.
  const int N = layout_.networks();
  for (int i = 0; i < N; ++i) {
    memories_.push_back(std::make_unique<ReplayBuffer>(t.replay_size, kObsSize));
    if (t.priority > 0) memories_.back()->enable_priorities(t.priority);
  }
  for (int l = 0; l < N * t.ensemble; ++l)
    learners_.push_back(std::make_unique<DoubleDqn>(d, seed * 7919 + uint64_t(l)));
  batches_.resize(learners_.size());
  if (learners_.size() > 1 && t.learner_threads > 1)
    helper_ = std::make_unique<Worker>(t.torch_threads);
  pending_.resize(size_t(t.num_envs) * layout_.controllers());
  ep_return_.assign(t.num_envs, 0);
  ep_dq_.assign(t.num_envs, DeltaQ{});
  ep_q_.assign(t.num_envs, 0);
  ep_len_.assign(t.num_envs, 0);
  ended_episode_.assign(t.num_envs, 0);
  actions_.assign(size_t(t.num_envs) * 2, 0);
  for (int e = 0; e < t.demo_envs; ++e) demo_.emplace_back(cfg_.task);
  demo_flag_.assign(t.num_envs, 0);
  for (int e = 0; e < t.num_envs; ++e) demo_flag_[e] = demonstrating(e);
  clock_.set(0);
}

VecEnv::StartSampler Trainer::start_sampler() const {
  // train.starts, with shares of paper and tight starts (train.paper_starts,
  // train.tight_starts) and a share near the door (train.door_starts). Plain paper starts return
  // nullptr, which keeps the env's random streams exactly as without options.
  const TrainConfig& t = cfg_.train;
  const StartDistribution main = t.starts;
  const double paper = t.paper_starts, tight = t.tight_starts, door = t.door_starts,
               depth = t.door_start_depth;
  if (main == StartDistribution::Paper && door <= 0 && tight <= 0) return nullptr;
  const TaskConfig task = cfg_.task;
  return [task, main, paper, tight, door, depth](Rng& rng, int) {
    StartDistribution d = main;
    // One draw picks the distribution: [0, paper) paper, [paper, paper + tight)
    // tight, the rest train.starts (no draw when both shares are 0).
    if (paper > 0 || tight > 0) {
      const double u = rng.uniform();
      if (u < paper)
        d = StartDistribution::Paper;
      else if (u < paper + tight)
        d = StartDistribution::Tight;
    }
    const bool near_door = door > 0 && rng.uniform() < door;
    return near_door ? draw_start(task, d, rng, depth) : draw_start(task, d, rng);
  };
}

bool Trainer::demonstrating(int env) const {
  return env < int(demo_.size()) && interactions_ < cfg_.train.demo_steps;
}

Trainer::~Trainer() = default;

bool Trainer::done() const {
  return cfg_.train.episodes > 0 ? episodes_ >= cfg_.train.episodes
                                 : interactions_ >= cfg_.train.steps;
}

void Trainer::push(int memory, Pending& p, const float* next_obs, bool terminal, bool flush_all) {
  const double gamma = cfg_.train.gamma;
  do {
    double g = 0, discount = 1;
    for (const auto& it : p.items) {
      g += discount * it.reward;
      discount *= gamma;
    }
    const float* obs = p.items.front().obs.data();
    const int action = p.items.front().action;
    const float cont = terminal ? 0.f : float(discount);
    const int64_t seq = memories_[size_t(memory)]->push(obs, action, float(g), next_obs, cont);
    const int copies = *cfg_.train.mirror ? 2 : 1;
    if (cfg_.train.stall_replay > 0) p.recent.push_back(seq);
    if (*cfg_.train.mirror) {  // its mirror image about x = 0 (core/sim/mirror.h)
      Obs m, m_next;
      mirror_observation(obs, m.data());
      mirror_observation(next_obs, m_next.data());
      const int m_action =
          layout_.actions() == kJointActions ? mirror_joint_action(action) : mirror_action(action);
      const int64_t mseq =
          memories_[size_t(memory)]->push(m.data(), m_action, float(g), m_next.data(), cont);
      if (cfg_.train.stall_replay > 0) p.recent.push_back(mseq);
    }
    if (cfg_.train.stall_replay > 0)
      while (int(p.recent.size()) > copies * cfg_.train.stall_steps) p.recent.pop_front();
    p.items.erase(p.items.begin());
  } while (flush_all && !p.items.empty());
}

// One interaction of every env (docs/design.md §4): act, step the envs,
// store the n-step transitions, record the episodes that ended, update.
void Trainer::step() {
  const double t_start = now_seconds();
  rows_.clear();
  const double eps = epsilon();
  act(eps);
  // Keep this step's observations: the vector env overwrites them on reset.
  const std::vector<float>& obs = vec_->obs();
  shaped_obs_.assign(obs.begin(), obs.end());
  vec_->step(actions_);
  interactions_ += vec_->size();
  store();
  record(eps);
  update();
  times_.total += now_seconds() - t_start;
}

void Trainer::act(double eps) {
  const TrainConfig& t = cfg_.train;
  const int E = vec_->size(), C = layout_.controllers(), A = layout_.actions();
  const std::vector<float>& obs = vec_->obs();
  // The last train.greedy_envs envs act greedily once ε has decayed: a
  // deterministic policy's dead ends (two robots pushing against each other
  // through the rod) then stay in the memory long enough to be learned away.
  const bool decayed = episodes_ >= int64_t(t.warmup_episodes) + t.eps_decay_episodes;
  const int first_greedy = decayed ? E - t.greedy_envs : E;

  // One forward pass per network for every env (and both robots); with a
  // helper thread the odd-numbered networks' run beside the even ones'. The
  // controllers act on the mean Q of their network's train.ensemble learners.
  q_.assign(size_t(E) * C * A, 0.f);
  const double t_act = now_seconds();
  const size_t N = memories_.size();
  forward_inputs_.resize(learners_.size());
  for (size_t l = 0; l < learners_.size(); ++l) {
    auto& in = forward_inputs_[l];
    in.obs.clear();
    in.rows.clear();  // index into q_ rows (e * controllers + c)
    for (int e = 0; e < E; ++e)
      for (int c = 0; c < C; ++c) {
        if (layout_.network_of(c) != int(l % N)) continue;
        const float* o = obs.data() + (size_t(e) * 2 + layout_.observed_robot(c)) * kObsSize;
        in.obs.insert(in.obs.end(), o, o + kObsSize);
        in.rows.push_back(e * C + c);
      }
    in.out.resize(in.rows.size() * A);
  }
  auto forward = [this](size_t l) {
    auto& in = forward_inputs_[l];
    learners_[l]->q_values(in.obs.data(), int(in.rows.size()), in.out.data());
  };
  split_over_threads(helper_.get(), learners_.size(), forward);
  // The sum of the K learners' Q, then divided once, as a model's ensemble does (model_policy.cpp).
  const size_t K = learners_.size() / N;
  for (size_t l = 0; l < learners_.size(); ++l) {
    const auto& in = forward_inputs_[l];
    for (size_t k = 0; k < in.rows.size(); ++k) {
      float* row = q_.data() + size_t(in.rows[k]) * A;
      const float* out = in.out.data() + k * A;
      for (int a = 0; a < A; ++a) row[a] += out[a];
    }
  }
  if (K > 1)
    for (float& q : q_) q /= float(K);
  times_.act_forward += now_seconds() - t_act;

  // ε-greedy per controller; a demonstrating env takes the scripted
  // controller's actions instead (the learner is off-policy).
  chosen_.assign(size_t(E) * C, 0);
  for (int e = 0; e < E; ++e) {
    const double phi = team_potential(cfg_.task, t.shaping, obs.data() + size_t(e) * 2 * kObsSize);
    const GreedyDecision g = layout_.greedy(q_.data() + size_t(e) * C * A);
    int* chosen = chosen_.data() + size_t(e) * C;
    for (int c = 0; c < C; ++c) {
      const double eps_e = e >= first_greedy ? 0.0 : eps;
      chosen[c] = rng_.uniform() < eps_e ? rng_.below(A) : g.chosen[size_t(c)];
    }
    if (demo_flag_[e]) {
      const std::array<int, 2> a = demo_[size_t(e)].act(vec_->env(e).state());
      const std::array<int, 2> as_chosen = layout_.chosen_for(a);
      std::copy_n(as_chosen.begin(), C, chosen);
    } else {
      const double q1 = paper_scale_q(g.max_q[0], t.reward_scale, phi),
                   q2 = paper_scale_q(g.max_q[1], t.reward_scale, phi);
      if (layout_.has_delta_q()) {
        ep_q_[e] += 0.5 * (q1 + q2);
        ep_dq_[e].add(q1, q2);
      } else {
        ep_q_[e] += q1;
      }
    }
    const std::array<int, 2> robot = layout_.robot_actions(chosen);
    actions_[size_t(e) * 2] = robot[0];
    actions_[size_t(e) * 2 + 1] = robot[1];
  }
}

void Trainer::store() {
  const TrainConfig& t = cfg_.train;
  const int E = vec_->size(), C = layout_.controllers();
  for (int e = 0; e < E; ++e) {
    const bool term = vec_->terminated()[e], trunc = vec_->truncated()[e];
    const float* before = shaped_obs_.data() + size_t(e) * 2 * kObsSize;
    const float* after = vec_->final_obs().data() + size_t(e) * 2 * kObsSize;
    const double phi = team_potential(cfg_.task, t.shaping, before);
    const double phi_next = term ? 0.0 : team_potential(cfg_.task, t.shaping, after);
    const float shaped = float(t.reward_scale * (vec_->rewards()[e] + t.gamma * phi_next - phi));
    for (int c = 0; c < C; ++c) {
      Pending& p = pending_[size_t(e * C + c)];
      const int robot = layout_.observed_robot(c);
      Pending::Item item;
      std::copy_n(before + robot * kObsSize, kObsSize, item.obs.begin());
      item.action = chosen_[size_t(e * C + c)];
      item.reward = shaped;
      p.items.push_back(item);
      const int memory = layout_.network_of(c);
      if (term || trunc) {
        push(memory, p, after + robot * kObsSize, term, true);
        // train.stall_replay: an episode that timed out marks its last steps,
        // and a share of every batch is drawn from them (docs/learning.md).
        if (vec_->infos()[e].outcome == Outcome::Timeout)
          for (int64_t seq : p.recent) memories_[size_t(memory)]->mark(seq);
        p.recent.clear();
      } else if (int(p.items.size()) >= t.n_step) {
        push(memory, p, after + robot * kObsSize, false, false);
      }
    }
  }
}

void Trainer::record(double eps) {
  std::fill(ended_episode_.begin(), ended_episode_.end(), 0);
  for (int e = 0; e < vec_->size(); ++e) {
    ep_return_[e] += vec_->rewards()[e];
    ++ep_len_[e];
    if (!(vec_->terminated()[e] || vec_->truncated()[e])) continue;
    const bool was_demo = demo_flag_[e];
    demo_flag_[e] = demonstrating(e);  // decided per episode, at its start
    if (e < int(demo_.size())) demo_[size_t(e)].reset();
    if (was_demo) {
      ++demo_episodes_;  // demonstrations are not the learner's episodes
    } else {
      ++episodes_;
      ended_episode_[size_t(e)] = episodes_;
      EpisodeRow row;
      row.episode = episodes_;
      row.step = interactions_;
      row.ret = ep_return_[e];
      return_sum_ += row.ret;
      row.avg_return = return_sum_ / double(episodes_);
      row.success = vec_->infos()[e].outcome == Outcome::Success;
      row.epsilon = eps;
      row.loss = last_loss_;
      row.mean_max_q = ep_q_[e] / ep_len_[e];
      row.delta_q = layout_.has_delta_q() ? ep_dq_[e].mean() : NAN;
      row.wall_time = clock_.seconds();
      rows_.push_back(row);
    }
    ep_return_[e] = ep_q_[e] = 0;
    ep_dq_[e] = DeltaQ{};
    ep_len_[e] = 0;
  }
}

void Trainer::update() {
  const TrainConfig& t = cfg_.train;
  since_update_ += vec_->size();
  if (t.lr_end != t.lr) {
    const double lr = learning_rate();
    for (auto& l : learners_) l->set_lr(lr);
  }
  while (since_update_ >= update_period(t)) {
    since_update_ -= update_period(t);
    if (episodes_ < t.warmup_episodes) continue;
    // Sample every learner's batch from its memory first (its own: the
    // train.ensemble learners of one memory see different batches; the random
    // stream's order is the same with or without a helper thread), then
    // update; the learners are independent, so the helper may run some
    // beside the others.
    const size_t N = memories_.size();
    std::vector<size_t> ready;
    for (size_t l = 0; l < learners_.size(); ++l) {
      ReplayBuffer& memory = *memories_[l % N];
      if (memory.size() < std::max<int64_t>(t.learning_starts, t.batch)) continue;
      if (memory.prioritized())
        memory.sample_prioritized(t.batch, priority_beta(), rng_, batches_[l]);
      else
        memory.sample(t.batch, rng_, batches_[l], int(std::lround(t.stall_replay * t.batch)));
      ready.push_back(l);
    }
    const double t0 = now_seconds();
    std::vector<float> losses(learners_.size(), 0.f);
    split_over_threads(helper_.get(), ready.size(), [&](size_t k) {
      losses[ready[k]] = learners_[ready[k]]->update(batches_[ready[k]]);
    });
    times_.update += now_seconds() - t0;
    for (size_t l : ready)
      if (memories_[l % N]->prioritized())
        memories_[l % N]->set_priorities(batches_[l].slot, learners_[l]->td_errors());
    for (size_t l : ready) {
      ++times_.updates;
      if (!std::isfinite(losses[l]))
        throw TrainingDiverged("the TD loss became " + std::to_string(losses[l]) +
                               " at interaction " + std::to_string(interactions_) +
                               "; the last checkpoint is kept");
    }
    // The loss shown (progress.csv, the status line): the last memory's, the
    // mean of its networks' with train.ensemble > 1.
    if (!ready.empty()) {
      double sum = 0;
      int count = 0;
      for (size_t l : ready)
        if (l % N == ready.back() % N) {
          sum += losses[l];
          ++count;
        }
      last_loss_ = sum / count;
    }
  }
}

std::vector<float> Trainer::paper_q(int e) const {
  const int A = actions();
  std::vector<float> out(size_t(layout_.controllers()) * A, 0.f);
  if (q_.empty() || shaped_obs_.empty()) return out;
  const double phi = team_potential(cfg_.task, cfg_.train.shaping, acted_obs(e));
  for (int k = 0; k < layout_.controllers() * A; ++k)
    out[size_t(k)] = float(paper_scale_q(q_[size_t(e * layout_.controllers()) * A + size_t(k)],
                                         cfg_.train.reward_scale, phi));
  return out;
}

std::vector<int> Trainer::chosen(int e) const {
  if (chosen_.empty()) return std::vector<int>(size_t(layout_.controllers()), 0);
  return std::vector<int>(chosen_.begin() + e * layout_.controllers(),
                          chosen_.begin() + (e + 1) * layout_.controllers());
}

namespace {
// From `from` at the start to `to` at train.steps interactions, linearly; `to` after.
double schedule(double from, double to, int64_t interactions, int64_t steps) {
  const double f = std::min(1.0, double(interactions) / double(std::max<int64_t>(1, steps)));
  return from + f * (to - from);
}
}  // namespace

double Trainer::learning_rate() const {
  return schedule(cfg_.train.lr, cfg_.train.lr_end, interactions_, cfg_.train.steps);
}

double Trainer::priority_beta() const {
  return schedule(cfg_.train.priority_beta, 1.0, interactions_, cfg_.train.steps);
}

ModelMeta Trainer::meta() const {
  ModelMeta m;
  m.algorithm = cfg_.train.algo;
  m.actions = actions();
  m.input = cfg_.train.input;
  m.head = cfg_.train.head;
  m.hidden = cfg_.train.hidden;
  m.interactions = interactions_;
  m.episodes = episodes_;
  m.shaping = cfg_.train.shaping;
  m.reward_scale = cfg_.train.reward_scale;
  m.members = cfg_.train.ensemble;
  return m;
}

LoadedModel Trainer::model_copy() {
  LoadedModel m;
  m.meta = meta();
  for (auto& l : learners_) {
    QNetwork net = network_for(m.meta);
    copy_parameters(l->model(), net);
    net->eval();
    m.nets.push_back(net);
  }
  return m;
}

void Trainer::save(const std::string& dir) {
  std::vector<QNetwork> nets;
  for (auto& l : learners_) nets.push_back(l->model());
  save_model(dir, meta(), nets);
}

}  // namespace rodcarry
