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
#include "core/sim/shaping.h"
#include "core/sim/starts.h"

namespace rodcarry {

namespace {
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
constexpr int64_t kMaxTrainerJsonBytes = 1 << 20;
constexpr int64_t kMaxTrainerPtBytes = int64_t(1) << 30;
constexpr int64_t kMaxInteractions = int64_t(100000000000);  // train.steps' upper bound

// An integer of trainer.json: a JSON integer within Int's range. nlohmann's
// get<Int>() also converts a fraction or a float like 1e30, which is undefined
// past Int's range (a damaged or hand-edited file); std::runtime_error here
// becomes the caller's InputError.
template <class Int>
Int integer(const nlohmann::json& v) {
  using L = std::numeric_limits<Int>;
  bool ok = false;
  if (v.is_number_unsigned())
    ok = v.get<uint64_t>() <= uint64_t(L::max());
  else if (v.is_number_integer())  // negative (a parsed non-negative one is unsigned)
    ok = L::is_signed && v.get<int64_t>() >= int64_t(L::min()) &&
         (v.get<int64_t>() < 0 || uint64_t(v.get<int64_t>()) <= uint64_t(L::max()));
  if (!ok) throw std::runtime_error("not an integer in range");
  return v.is_number_unsigned() ? Int(v.get<uint64_t>()) : Int(v.get<int64_t>());
}
template <class Int>
std::vector<Int> integers(const nlohmann::json& v) {
  if (!v.is_array()) throw std::runtime_error("not a list");
  std::vector<Int> out;
  for (const auto& x : v) out.push_back(integer<Int>(x));
  return out;
}
template <class Int, size_t N>
std::array<Int, N> integer_array(const nlohmann::json& v) {
  const auto xs = integers<Int>(v);
  if (xs.size() != N) throw std::runtime_error("not a list of " + std::to_string(N));
  std::array<Int, N> out{};
  std::copy(xs.begin(), xs.end(), out.begin());
  return out;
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

struct Trainer::Pending {
  struct Item {
    Obs obs;
    int action;
    float reward;
  };
  std::vector<Item> items;
  // train.stall_replay: the sequence numbers of the last train.stall_steps
  // transitions this controller stored in this episode (oldest first).
  std::deque<int64_t> recent;
};

Trainer::Trainer(const Config& config, uint64_t seed)
    : cfg_(config), seed_(seed), rng_(seed, 0x7a11) {
  const TrainConfig& t = cfg_.train;
  centralized_ = t.algo == Algo::Centralized;
  heterogeneous_ = t.algo == Algo::Heterogeneous;
  controllers_ = rodcarry::controllers(t.algo);
  pin_blas_threads();
  torch::set_num_threads(t.torch_threads);
  vec_ = std::make_unique<VecEnv>(cfg_.task, t.num_envs, seed, start_sampler());
  DqnConfig d;
  d.actions = network_actions(t.algo);
  d.input = t.input;
  d.head = t.head;
  d.lr = t.lr;
  d.loss = t.loss;
  d.target = t.target;
  d.tau = t.tau;
  d.target_period = t.target_period;
  // One update per learner every update_every interactions.
  d.average_tau =
      t.average_over > 0 ? std::min(1.0, double(update_period(t)) / double(t.average_over)) : 0.0;
  for (int i = 0; i < network_count(t.algo); ++i) {
    learners_.push_back(std::make_unique<DoubleDqn>(d, seed * 7919 + uint64_t(i)));
    memories_.push_back(std::make_unique<ReplayBuffer>(t.replay_size, kObsSize));
    if (t.priority > 0) memories_.back()->enable_priorities(t.priority);
  }
  batches_.resize(learners_.size());
  if (learners_.size() > 1 && t.learner_threads > 1) helper_ = std::make_unique<Worker>();
  pending_.resize(size_t(t.num_envs) * controllers_);
  ep_return_.assign(t.num_envs, 0);
  ep_dq_.assign(t.num_envs, DeltaQ{});
  ep_q_.assign(t.num_envs, 0);
  ep_len_.assign(t.num_envs, 0);
  ended_episode_.assign(t.num_envs, 0);
  actions_.assign(size_t(t.num_envs) * 2, 0);
  for (int e = 0; e < t.demo_envs; ++e) demo_.emplace_back(cfg_.task);
  demo_flag_.assign(t.num_envs, 0);
  for (int e = 0; e < t.num_envs; ++e) demo_flag_[e] = demonstrating(e);
  start_time_ = now_seconds();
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
    const int64_t seq =
        memories_[size_t(memory)]->push(p.items.front().obs.data(), p.items.front().action,
                                        float(g), next_obs, terminal ? 0.f : float(discount));
    if (cfg_.train.stall_replay > 0) {
      p.recent.push_back(seq);
      if (int(p.recent.size()) > cfg_.train.stall_steps) p.recent.pop_front();
    }
    p.items.erase(p.items.begin());
  } while (flush_all && !p.items.empty());
}

void Trainer::step() {
  const double t_start = now_seconds();
  rows_.clear();
  const TrainConfig& t = cfg_.train;
  const int E = vec_->size();
  const std::vector<float>& obs = vec_->obs();
  const int A = actions();
  const double eps = epsilon();
  // The last train.greedy_envs envs act greedily once ε has decayed: a
  // deterministic policy's dead ends (two robots pushing against each other
  // through the rod) then stay in the memory long enough to be learned away.
  const bool decayed = episodes_ >= int64_t(t.warmup_episodes) + t.eps_decay_episodes;
  const int first_greedy = decayed ? E - t.greedy_envs : E;

  // One forward pass per network for every env (and both robots); with a
  // helper thread the second network's runs beside the first.
  q_.assign(size_t(E) * controllers_ * A, 0.f);
  const double t_act = now_seconds();
  forward_inputs_.resize(learners_.size());
  for (size_t l = 0; l < learners_.size(); ++l) {
    auto& in = forward_inputs_[l];
    in.obs.clear();
    in.rows.clear();  // index into q_ rows (e * controllers + c)
    for (int e = 0; e < E; ++e)
      for (int c = 0; c < controllers_; ++c) {
        if (heterogeneous_ && c != int(l)) continue;
        const float* o = obs.data() + (size_t(e) * 2 + c) * kObsSize;
        in.obs.insert(in.obs.end(), o, o + kObsSize);
        in.rows.push_back(e * controllers_ + c);
      }
    in.out.resize(in.rows.size() * A);
  }
  auto forward = [this](size_t l) {
    auto& in = forward_inputs_[l];
    learners_[l]->q_values(in.obs.data(), int(in.rows.size()), in.out.data());
  };
  if (helper_) helper_->run([&] { forward(1); });
  forward(0);
  for (size_t l = helper_ ? 2 : 1; l < learners_.size(); ++l) forward(l);
  if (helper_) helper_->wait();
  for (size_t l = 0; l < learners_.size(); ++l) {
    const auto& in = forward_inputs_[l];
    for (size_t k = 0; k < in.rows.size(); ++k)
      std::copy_n(in.out.begin() + k * A, A, q_.begin() + size_t(in.rows[k]) * A);
  }
  times_.act_forward += now_seconds() - t_act;

  chosen_.assign(size_t(E) * controllers_, 0);
  for (int e = 0; e < E; ++e) {
    const double phi = team_potential(cfg_.task, t.shaping, obs.data() + size_t(e) * 2 * kObsSize);
    std::array<double, 2> maxq{};
    for (int c = 0; c < controllers_; ++c) {
      const float* q = q_.data() + size_t(e * controllers_ + c) * A;
      const int greedy = int(std::max_element(q, q + A) - q);
      maxq[c] = paper_scale_q(q[greedy], t.reward_scale, phi);
      const double eps_e = e >= first_greedy ? 0.0 : eps;
      chosen_[size_t(e * controllers_ + c)] = rng_.uniform() < eps_e ? rng_.below(A) : greedy;
    }
    if (demo_flag_[e]) {
      // A scripted-controller demonstration: its actions go into the memory
      // like the learner's own (the learner is off-policy).
      const std::array<int, 2> a = demo_[size_t(e)].act(vec_->env(e).state());
      actions_[size_t(e) * 2] = a[0];
      actions_[size_t(e) * 2 + 1] = a[1];
      if (centralized_)
        chosen_[size_t(e)] = a[0] * kActions + a[1];
      else
        chosen_[size_t(e) * 2] = a[0], chosen_[size_t(e) * 2 + 1] = a[1];
    } else if (centralized_) {
      actions_[size_t(e) * 2] = chosen_[size_t(e)] / kActions;
      actions_[size_t(e) * 2 + 1] = chosen_[size_t(e)] % kActions;
      ep_q_[e] += maxq[0];
    } else {
      actions_[size_t(e) * 2] = chosen_[size_t(e) * 2];
      actions_[size_t(e) * 2 + 1] = chosen_[size_t(e) * 2 + 1];
      ep_q_[e] += 0.5 * (maxq[0] + maxq[1]);
      ep_dq_[e].add(maxq[0], maxq[1]);
    }
  }

  // Keep this step's observations: the vector env overwrites them on reset.
  shaped_obs_.assign(obs.begin(), obs.end());
  vec_->step(actions_);
  interactions_ += E;

  std::fill(ended_episode_.begin(), ended_episode_.end(), 0);
  for (int e = 0; e < E; ++e) {
    const bool term = vec_->terminated()[e], trunc = vec_->truncated()[e];
    const float r = vec_->rewards()[e];
    const float* before = shaped_obs_.data() + size_t(e) * 2 * kObsSize;
    const float* after = vec_->final_obs().data() + size_t(e) * 2 * kObsSize;
    const double phi = team_potential(cfg_.task, t.shaping, before);
    const double phi_next = term ? 0.0 : team_potential(cfg_.task, t.shaping, after);
    const float shaped = float(t.reward_scale * (r + t.gamma * phi_next - phi));
    for (int c = 0; c < controllers_; ++c) {
      Pending& p = pending_[size_t(e * controllers_ + c)];
      Pending::Item item;
      std::copy_n(before + c * kObsSize, kObsSize, item.obs.begin());
      item.action = chosen_[size_t(e * controllers_ + c)];
      item.reward = shaped;
      p.items.push_back(item);
      const int memory = heterogeneous_ ? c : 0;
      if (term || trunc) {
        push(memory, p, after + c * kObsSize, term, true);
        // train.stall_replay: an episode that timed out marks its last steps,
        // and a share of every batch is drawn from them (docs/learning.md).
        if (vec_->infos()[e].outcome == Outcome::Timeout)
          for (int64_t seq : p.recent) memories_[size_t(memory)]->mark(seq);
        p.recent.clear();
      } else if (int(p.items.size()) >= t.n_step) {
        push(memory, p, after + c * kObsSize, false, false);
      }
    }
    ep_return_[e] += r;
    ++ep_len_[e];
    if (!(term || trunc)) continue;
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
      row.delta_q = centralized_ ? NAN : ep_dq_[e].mean();
      row.wall_time = now_seconds() - start_time_;
      rows_.push_back(row);
    }
    ep_return_[e] = ep_q_[e] = 0;
    ep_dq_[e] = DeltaQ{};
    ep_len_[e] = 0;
  }

  since_update_ += E;
  if (t.lr_end != t.lr) {
    const double lr = learning_rate();
    for (auto& l : learners_) l->set_lr(lr);
  }
  while (since_update_ >= update_period(t)) {
    since_update_ -= update_period(t);
    if (episodes_ < t.warmup_episodes) continue;
    // Sample every learner's batch first (the random stream's order is the
    // same with or without a helper thread), then update; the learners are
    // independent, so the helper may run the second beside the first.
    std::vector<size_t> ready;
    for (size_t l = 0; l < learners_.size(); ++l) {
      if (memories_[l]->size() < std::max<int64_t>(t.learning_starts, t.batch)) continue;
      if (memories_[l]->prioritized())
        memories_[l]->sample_prioritized(t.batch, priority_beta(), rng_, batches_[l]);
      else
        memories_[l]->sample(t.batch, rng_, batches_[l],
                             int(std::lround(t.stall_replay * t.batch)));
      ready.push_back(l);
    }
    const double t0 = now_seconds();
    std::vector<float> losses(learners_.size(), 0.f);
    const bool parallel = helper_ && ready.size() == 2;
    if (parallel)
      helper_->run([&] { losses[ready[1]] = learners_[ready[1]]->update(batches_[ready[1]]); });
    for (size_t k = 0; k < ready.size(); ++k)
      if (!(parallel && k == 1)) losses[ready[k]] = learners_[ready[k]]->update(batches_[ready[k]]);
    if (parallel) helper_->wait();
    times_.update += now_seconds() - t0;
    for (size_t l : ready)
      if (memories_[l]->prioritized())
        memories_[l]->set_priorities(batches_[l].slot, learners_[l]->td_errors());
    for (size_t l : ready) {
      ++times_.updates;
      if (!std::isfinite(losses[l]))
        throw TrainingDiverged("the TD loss became " + std::to_string(losses[l]) +
                               " at interaction " + std::to_string(interactions_) +
                               "; the last checkpoint is kept");
      last_loss_ = losses[l];
    }
  }
  times_.total += now_seconds() - t_start;
}

std::vector<float> Trainer::paper_q(int e) const {
  const int A = actions();
  std::vector<float> out(size_t(controllers_) * A, 0.f);
  if (q_.empty() || shaped_obs_.empty()) return out;
  const double phi = team_potential(cfg_.task, cfg_.train.shaping, acted_obs(e));
  for (int k = 0; k < controllers_ * A; ++k)
    out[size_t(k)] = float(
        paper_scale_q(q_[size_t(e * controllers_) * A + size_t(k)], cfg_.train.reward_scale, phi));
  return out;
}

std::vector<int> Trainer::chosen(int e) const {
  if (chosen_.empty()) return std::vector<int>(size_t(controllers_), 0);
  return std::vector<int>(chosen_.begin() + e * controllers_,
                          chosen_.begin() + (e + 1) * controllers_);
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
  m.interactions = interactions_;
  m.episodes = episodes_;
  m.shaping = cfg_.train.shaping;
  m.reward_scale = cfg_.train.reward_scale;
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

void Trainer::save_checkpoint(const std::string& dir) {
  namespace fs = std::filesystem;
  save(dir);
  torch::serialize::OutputArchive archive;
  for (size_t l = 0; l < learners_.size(); ++l) {
    torch::serialize::OutputArchive target, optim;
    learners_[l]->target()->save(target);
    learners_[l]->optimizer().save(optim);
    archive.write("target" + std::to_string(l), target);
    archive.write("adam" + std::to_string(l), optim);
    if (learners_[l]->averaging()) {  // weights.pt holds the average; the online network goes here
      torch::serialize::OutputArchive online;
      learners_[l]->online()->save(online);
      archive.write("online" + std::to_string(l), online);
    }
  }
  // Into memory first: torch's file writer cannot report a full disk (it
  // throws from a destructor); write_file_atomically checks every write.
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file_atomically((fs::path(dir) / "trainer.pt").string(), bytes.str());
  nlohmann::ordered_json j;
  j["interactions"] = interactions_;
  j["episodes"] = episodes_;
  j["demo_episodes"] = demo_episodes_;
  j["return_sum"] = return_sum_;
  j["last_loss"] = last_loss_;
  j["updates"] = learners_[0]->updates();
  j["rng"] = rng_.state();
  j["seed"] = seed_;
  j["algo"] = name_of(cfg_.train.algo);
  j["wall_time"] =
      now_seconds() - start_time_;  // progress.csv's wall_time goes on from here after a resume
  j["config"] = to_toml(cfg_);
  // Everything in flight, so that a resume is exact.
  nlohmann::ordered_json st;
  const VecEnv::State vs = vec_->state();
  nlohmann::ordered_json tapes = nlohmann::ordered_json::array();
  for (const auto& t : vs.tapes) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& x : t.actions) a.push_back(x[0] * kActions + x[1]);
    tapes.push_back({{"start", {t.start.x, t.start.y, t.start.phi, t.start.theta1, t.start.theta2}},
                     {"actions", a}});
  }
  st["tapes"] = tapes;
  st["env_rngs"] = vs.rngs;
  nlohmann::ordered_json pend = nlohmann::ordered_json::array();
  for (const auto& p : pending_) {
    nlohmann::ordered_json items = nlohmann::ordered_json::array();
    for (const auto& it : p.items)
      items.push_back({{"obs", std::vector<float>(it.obs.begin(), it.obs.end())},
                       {"action", it.action},
                       {"reward", it.reward}});
    pend.push_back(items);
  }
  st["pending"] = pend;
  nlohmann::ordered_json recent = nlohmann::ordered_json::array();
  for (const auto& p : pending_)
    recent.push_back(std::vector<int64_t>(p.recent.begin(), p.recent.end()));
  st["recent"] = recent;
  st["ep_return"] = ep_return_;
  st["ep_q"] = ep_q_;
  nlohmann::ordered_json dq = nlohmann::ordered_json::array();
  for (const auto& d : ep_dq_) dq.push_back({d.sum, d.steps});
  st["ep_dq"] = dq;
  st["ep_len"] = ep_len_;
  st["demo_flag"] = std::vector<int>(demo_flag_.begin(), demo_flag_.end());
  nlohmann::ordered_json demo = nlohmann::ordered_json::array();
  for (const auto& d : demo_) demo.push_back(d.memory());
  st["demo"] = demo;
  st["since_update"] = since_update_;
  st["memory"] = cfg_.train.save_memory;
  j["state"] = st;
  if (cfg_.train.save_memory)
    for (size_t l = 0; l < memories_.size(); ++l)
      write_file_atomically((fs::path(dir) / ("memory" + std::to_string(l) + ".bin")).string(),
                            memories_[l]->save());
  write_file_atomically((fs::path(dir) / "trainer.json").string(), j.dump(1) + "\n");
}

bool Trainer::load_checkpoint(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path p(dir);
  const std::string where = "checkpoint " + dir + ": ";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(
        read_file((p / "trainer.json").string(), kMaxTrainerJsonBytes, "trainer state"));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {
    throw InputError(where + "trainer.json is malformed");
  }
  struct Counters {
    int64_t interactions, episodes, demo_episodes, updates;
    double return_sum, last_loss;
    std::array<uint64_t, 4> rng;
    uint64_t seed;
    std::string algo;
  } c{};
  try {
    c.interactions = integer<int64_t>(j.at("interactions"));
    c.episodes = integer<int64_t>(j.at("episodes"));
    c.demo_episodes = integer<int64_t>(j.at("demo_episodes"));
    c.updates = integer<int64_t>(j.at("updates"));
    c.return_sum = j.at("return_sum").get<double>();
    c.last_loss = j.at("last_loss").get<double>();
    c.rng = integer_array<uint64_t, 4>(j.at("rng"));
    c.seed = integer<uint64_t>(j.at("seed"));
    c.algo = j.value("algo", std::string());
  } catch (const std::exception&) {
    throw InputError(where + "trainer.json lacks a field or has one of the wrong type");
  }
  if (c.algo != name_of(cfg_.train.algo))
    throw InputError(where + "it is of algorithm '" + c.algo + "', not '" +
                     name_of(cfg_.train.algo) + "'");
  // Counters a real run can have: a hand-edited or damaged file is refused.
  const bool sane = c.interactions >= 0 && c.interactions <= kMaxInteractions + 1024 &&
                    c.episodes >= 0 && c.episodes <= c.interactions && c.demo_episodes >= 0 &&
                    c.demo_episodes <= c.interactions && c.updates >= 0 &&
                    c.updates <= c.interactions && std::isfinite(c.return_sum) &&
                    std::isfinite(c.last_loss) && (c.rng[0] | c.rng[1] | c.rng[2] | c.rng[3]) != 0;
  if (!sane)
    throw InputError(
        where +
        "trainer.json has counters no run can have (interactions, episodes, updates or RNG)");
  if (j.contains("config") && j["config"].is_string()) {
    const Config recorded = parse_run_config(j["config"].get<std::string>(), dir + "/trainer.json");
    for (const auto& d : config_differences(cfg_, recorded)) {
      const std::string key = d.substr(0, d.find(' '));
      if (!resume_may_change(key))
        throw ConfigContradiction("the run's config.toml contradicts its checkpoint " + dir + ": " +
                                  d);
    }
  }
  LoadedModel m = load_model(dir);
  // An ensemble final/ (train.ensemble_lag) resumes from its member 0, the network trained last.
  if (m.nets.size() != learners_.size() * size_t(m.meta.members))
    throw InputError(where + "it has the wrong number of networks");
  const std::string pt =
      read_file((p / "trainer.pt").string(), kMaxTrainerPtBytes, "trainer state");
  try {
    torch::serialize::InputArchive archive;
    std::istringstream in(pt);
    archive.load_from(in);
    for (size_t l = 0; l < learners_.size(); ++l) {
      torch::serialize::InputArchive target, optim, online;
      archive.read("target" + std::to_string(l), target);
      archive.read("adam" + std::to_string(l), optim);
      const bool has_online =
          learners_[l]->averaging() && archive.try_read("online" + std::to_string(l), online);
      copy_parameters(m.nets[l], learners_[l]->model());
      // A checkpoint saved without averaging (train.average_over 0): its
      // network is the online one, and the average starts from it.
      if (learners_[l]->averaging()) {
        if (has_online)
          learners_[l]->online()->load(online);
        else
          copy_parameters(m.nets[l], learners_[l]->online());
      }
      learners_[l]->target()->load(target);
      learners_[l]->optimizer().load(optim);
      learners_[l]->set_updates(c.updates);
    }
  } catch (const std::exception&) {
    // Not e.what(): LibTorch's messages carry a stack trace.
    throw InputError(
        where + "trainer.pt is unreadable (truncated, empty or not a checkpoint of this learner)");
  }
  interactions_ = c.interactions;
  episodes_ = c.episodes;
  demo_episodes_ = c.demo_episodes;
  return_sum_ = c.return_sum;
  last_loss_ = c.last_loss;
  rng_.set_state(c.rng);
  seed_ = c.seed;
  start_time_ = now_seconds() - std::max(0.0, j.value("wall_time", 0.0));
  if (restore_in_flight(p, j)) return true;
  // Fresh episodes from streams that depend on where the run resumes.
  vec_ = std::make_unique<VecEnv>(cfg_.task, cfg_.train.num_envs,
                                  seed_ ^ (uint64_t(interactions_) * 0x9E37ULL), start_sampler());
  for (auto& pend : pending_) {
    pend.items.clear();
    pend.recent.clear();
  }
  for (auto& d : demo_) d.reset();
  for (int e = 0; e < vec_->size(); ++e) {
    demo_flag_[size_t(e)] = demonstrating(e);
    ep_return_[size_t(e)] = ep_q_[size_t(e)] = 0;
    ep_dq_[size_t(e)] = DeltaQ{};
    ep_len_[size_t(e)] = 0;
  }
  since_update_ = 0;
  return false;
}

bool Trainer::restore_in_flight(const std::filesystem::path& dir, const nlohmann::json& j) {
  if (!j.contains("state") || !cfg_.train.save_memory) return false;
  const auto& st = j["state"];
  if (!st.value("memory", false)) return false;
  for (size_t l = 0; l < memories_.size(); ++l) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(dir / ("memory" + std::to_string(l) + ".bin"), ec))
      return false;
  }
  const std::string where = "checkpoint " + dir.string() + ": ";
  try {
    VecEnv::State vs;
    for (const auto& t : st.at("tapes")) {
      EnvTape tape;
      const auto s = t.at("start").get<std::vector<double>>();
      if (s.size() != 5) throw std::runtime_error("start");
      tape.start = {s[0], s[1], s[2], s[3], s[4]};
      for (int a : integers<int>(t.at("actions")))
        tape.actions.push_back({a / kActions, a % kActions});
      vs.tapes.push_back(tape);
    }
    for (const auto& r : st.at("env_rngs")) vs.rngs.push_back(integer_array<uint64_t, 4>(r));
    const auto& pend = st.at("pending");
    const auto ep_return = st.at("ep_return").get<std::vector<double>>();
    const auto ep_q = st.at("ep_q").get<std::vector<double>>();
    std::vector<std::pair<double, int>> ep_dq;
    for (const auto& d : st.at("ep_dq")) {
      if (!d.is_array() || d.size() != 2) throw std::runtime_error("ep_dq");
      ep_dq.push_back({d[0].get<double>(), integer<int>(d[1])});
    }
    const auto ep_len = integers<int>(st.at("ep_len"));
    const auto demo_flag = integers<int>(st.at("demo_flag"));
    std::vector<std::array<int, 4>> demo;
    for (const auto& d : st.at("demo")) demo.push_back(integer_array<int, 4>(d));
    const size_t E = size_t(cfg_.train.num_envs);
    if (pend.size() != pending_.size() || ep_return.size() != E || ep_q.size() != E ||
        ep_dq.size() != E || ep_len.size() != E || demo_flag.size() != E ||
        demo.size() != demo_.size())
      throw std::runtime_error("sizes");
    vec_->restore(vs);
    for (size_t k = 0; k < pending_.size(); ++k) {
      pending_[k].items.clear();
      for (const auto& it : pend[k]) {
        Pending::Item item;
        const auto obs = it.at("obs").get<std::vector<float>>();
        if (obs.size() != size_t(kObsSize)) throw std::runtime_error("obs");
        std::copy(obs.begin(), obs.end(), item.obs.begin());
        item.action = integer<int>(it.at("action"));
        item.reward = it.at("reward").get<float>();
        pending_[k].items.push_back(item);
      }
      // A checkpoint from before train.stall_replay has no "recent" (and was
      // not trained with it).
      pending_[k].recent.clear();
      if (st.contains("recent")) {
        const auto r = integers<int64_t>(st.at("recent").at(k));
        if (int(r.size()) > cfg_.train.stall_steps) throw std::runtime_error("recent");
        pending_[k].recent.assign(r.begin(), r.end());
      }
    }
    for (size_t e = 0; e < E; ++e) {
      ep_return_[e] = ep_return[e];
      ep_q_[e] = ep_q[e];
      ep_dq_[e] = DeltaQ{ep_dq[e].first, ep_dq[e].second};
      ep_len_[e] = ep_len[e];
      demo_flag_[e] = uint8_t(demo_flag[e] != 0);
    }
    for (size_t d = 0; d < demo_.size(); ++d) demo_[d].set_memory(demo[d]);
    since_update_ = integer<int64_t>(st.at("since_update"));
    for (size_t l = 0; l < memories_.size(); ++l)
      memories_[l]->load(read_file((dir / ("memory" + std::to_string(l) + ".bin")).string(),
                                   int64_t(1) << 40, "replay memory"));
  } catch (const InputError& e) {
    throw InputError(where + e.what());
  } catch (const std::exception&) {
    throw InputError(where + "trainer.json's episodes in flight are damaged");
  }
  return true;
}

}  // namespace rodcarry
