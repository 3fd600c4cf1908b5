// A trainer's checkpoint (docs/design.md §7): Trainer::save_checkpoint and
// Trainer::load_checkpoint (core/learn/trainer.h), and a run's checkpoint
// folder of several members (core/learn/checkpoint.h).
#include "core/learn/checkpoint.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/run_dir.h"

namespace rodcarry {

namespace {

// An integer of trainer.json: a JSON integer within Int's range. nlohmann's
// get<Int>() also converts a fraction or a float like 1e30, which is undefined
// past Int's range (a damaged or hand-edited file; found by fuzzing);
// std::runtime_error here becomes the caller's InputError.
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
constexpr int64_t kMaxTrainerJsonBytes = 1 << 20;
constexpr int64_t kMaxTrainerPtBytes = int64_t(1) << 30;
constexpr int64_t kMaxInteractions = int64_t(100000000000);  // train.steps' upper bound
}  // namespace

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
  j["wall_time"] = clock_.seconds();  // progress.csv's wall_time goes on from here after a resume
  j["config"] = to_toml(cfg_);
  // Everything in flight, so that a resume is exact.
  nlohmann::ordered_json st;
  const VecEnv::State vs = vec_->state();
  nlohmann::ordered_json tapes = nlohmann::ordered_json::array();
  for (const auto& t : vs.tapes) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& x : t.actions) a.push_back(joint_action(x));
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

namespace {

// trainer.json's counters.
struct Counters {
  int64_t interactions, episodes, demo_episodes, updates;
  double return_sum, last_loss;
  std::array<uint64_t, 4> rng;
  uint64_t seed;
  std::string algo;
};

// The counters of trainer.json `j`, refused (InputError) when missing or of
// values no run can have.
Counters read_counters(const nlohmann::json& j, const std::string& where) {
  Counters c{};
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
  return c;
}

// trainer.pt (`pt_path`: target networks, Adam, the online networks when
// averaging) into `learners`, whose networks become model `m`'s.
void load_learners(std::vector<std::unique_ptr<DoubleDqn>>& learners, LoadedModel& m,
                   const std::string& pt_path, int64_t updates, const std::string& where) {
  const std::string pt = read_file(pt_path, kMaxTrainerPtBytes, "trainer state");
  try {
    torch::serialize::InputArchive archive;
    std::istringstream in(pt);
    archive.load_from(in);
    for (size_t l = 0; l < learners.size(); ++l) {
      torch::serialize::InputArchive target, optim, online;
      archive.read("target" + std::to_string(l), target);
      archive.read("adam" + std::to_string(l), optim);
      const bool has_online =
          learners[l]->averaging() && archive.try_read("online" + std::to_string(l), online);
      copy_parameters(m.nets[l], learners[l]->model());
      // A checkpoint saved without averaging (train.average_over 0): its
      // network is the online one, and the average starts from it.
      if (learners[l]->averaging()) {
        if (has_online)
          learners[l]->online()->load(online);
        else
          copy_parameters(m.nets[l], learners[l]->online());
      }
      learners[l]->target()->load(target);
      learners[l]->optimizer().load(optim);
      learners[l]->set_updates(updates);
    }
  } catch (const std::exception&) {
    // Not e.what(): LibTorch's messages carry a stack trace.
    throw InputError(
        where + "trainer.pt is unreadable (truncated, empty or not a checkpoint of this learner)");
  }
}

}  // namespace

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
  const Counters c = read_counters(j, where);
  if (c.algo != name_of(cfg_.train.algo))
    throw InputError(where + "it is of algorithm '" + c.algo + "', not '" +
                     name_of(cfg_.train.algo) + "'");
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
  // An ensemble final/ (train.ensemble_lag) resumes from its first train.ensemble members,
  // the networks trained last.
  const int K = cfg_.train.ensemble;
  if (m.meta.members % K != 0 || m.nets.size() != learners_.size() * size_t(m.meta.members / K))
    throw InputError(where + "it has the wrong number of networks");
  load_learners(learners_, m, (p / "trainer.pt").string(), c.updates, where);
  interactions_ = c.interactions;
  episodes_ = c.episodes;
  demo_episodes_ = c.demo_episodes;
  return_sum_ = c.return_sum;
  last_loss_ = c.last_loss;
  rng_.set_state(c.rng);
  seed_ = c.seed;
  clock_.set(std::max(0.0, j.value("wall_time", 0.0)));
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
  // A memory the checkpoint holds is used whatever train.save_memory says now:
  // that key decides what the next checkpoints hold, not what this one gives.
  if (!j.contains("state")) return false;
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
      for (int a : integers<int>(t.at("actions"))) tape.actions.push_back(split_joint(a));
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

bool load_members(std::vector<std::unique_ptr<Trainer>>& members, const std::string& cp) {
  bool exact = true;
  for (size_t k = 0; k < members.size(); ++k)
    exact = members[k]->load_checkpoint(member_dir(cp, k, members.size())) && exact;
  return exact;
}

LoadedModel members_ensemble(std::vector<LoadedModel> parts) {
  int64_t episodes = 0;
  std::vector<std::string> names;
  for (const LoadedModel& m : parts) {
    episodes += m.meta.episodes;
    names.push_back("member " + std::to_string(names.size() + 1));
  }
  LoadedModel e = ensemble_of(std::move(parts), names);
  e.meta.episodes = episodes;
  return e;
}

void write_checkpoint(std::vector<std::unique_ptr<Trainer>>& members, const std::string& run_dir,
                      const std::string& target,
                      const std::function<void(const std::string&, int)>& adjust) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(target).parent_path(), ec);
  const std::string staged = target + ".tmp." + std::to_string(::getpid());
  fs::remove_all(staged, ec);
  const size_t n = members.size();
  try {
    std::vector<LoadedModel> parts;
    for (size_t k = 0; k < n; ++k) {
      const std::string at = member_dir(staged, k, n);
      members[k]->save_checkpoint(at);
      if (adjust) adjust(at, int(k));
      if (n > 1) parts.push_back(load_model(at));
    }
    if (n > 1) {  // the checkpoint's model: the members' ensemble
      LoadedModel e = members_ensemble(std::move(parts));
      save_model(staged, e.meta, e.nets);
    }
    replace_directory(staged, target);
  } catch (...) {
    fs::remove_all(staged, ec);
    throw;
  }
  for (const CheckpointDir& cp : list_checkpoints(run_dir))
    if (fs::path(cp.path) != fs::path(target))
      for (size_t k = 0; k < n; ++k)
        for (int l = 0; l < 2; ++l)
          fs::remove(fs::path(member_dir(cp.path, k, n)) / ("memory" + std::to_string(l) + ".bin"),
                     ec);
}

}  // namespace rodcarry
