#include "core/sim/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "core/sim/error.h"
#include "core/sim/starts.h"
#include "core/sim/stats.h"

namespace rodcarry {

void RandomPolicy::act(const float*, int n, Rng* rngs, Decision* out) {
  for (int e = 0; e < n; ++e) out[e].actions = {rngs[e].below(kActions), rngs[e].below(kActions)};
}

InitialCondition trial_start(const TaskConfig& task, uint64_t seed, int trial,
                             StartDistribution dist) {
  Rng rng(seed, 0x7a1a1000ULL + uint64_t(trial));
  return draw_start(task, dist, rng);
}

namespace {

// One slot of a worker's lockstep batch.
struct Slot {
  int trial = -1;
  std::unique_ptr<Env> env;
  Rng policy_rng, noise_rng;
  DeltaQ dq;
  TrialResult result;
};

// What the totals need of one trial.
struct Tally {
  Outcome outcome = Outcome::Running;
  int steps = 0;
  double delta_q = 0;
  std::unique_ptr<TrialResult> failed;  // a trial that did not succeed, when they are kept
};

// The totals of a streamed evaluation: each finished chunk is handed in and
// folded in trial order (chunks that finish early wait for the ones before
// them), so the sums are those of a pass over every trial in order.
class Fold {
 public:
  explicit Fold(int keep_failures) : keep_failures_(keep_failures) {}
  void add(int chunk, std::vector<Tally> tallies) {
    std::lock_guard<std::mutex> lock(mutex_);
    waiting_.emplace(chunk, std::move(tallies));
    for (auto it = waiting_.find(next_); it != waiting_.end(); it = waiting_.find(next_)) {
      for (const Tally& t : it->second) {
        if (t.outcome == Outcome::Success) {
          ++success;
          steps_success += t.steps;
        } else if (t.outcome == Outcome::Wall) {
          ++wall;
        } else {
          ++timeout;
        }
        dq.add(t.delta_q);
        if (t.failed && int(failed.size()) < keep_failures_) {
          failed_index.push_back(first_trial_);
          failed.push_back(std::move(*t.failed));
        }
        ++first_trial_;
      }
      waiting_.erase(it);
      ++next_;
    }
  }
  int success = 0, wall = 0, timeout = 0;
  double steps_success = 0;
  RunningMeanStd dq;
  std::vector<int> failed_index;
  std::vector<TrialResult> failed;

 private:
  int keep_failures_ = 0;
  int first_trial_ = 0;  // the trial the next folded tally is of
  std::mutex mutex_;
  int next_ = 0;
  std::map<int, std::vector<Tally>> waiting_;
};

// Trials go in fixed chunks of `batch` (chunk c is trials c·batch ...), each
// run in lockstep until its last trial ends. A chunk's forward passes then
// see the same rows whatever the thread count or timing, so results, ΔQ
// included, are the same bit for bit from run to run.
void run_worker(const TaskConfig& task, Policy& policy, const EvalOptions& opt,
                std::atomic<int>& next_chunk, std::vector<TrialResult>& results, Fold* fold) {
  const int batch = std::max(1, opt.batch);
  std::vector<Slot> slots(batch);
  for (auto& s : slots) s.env = std::make_unique<Env>(task, opt.keep_trajectories);
  std::vector<float> obs(size_t(batch) * 2 * kObsSize);
  std::vector<Decision> dec(batch);
  std::vector<Rng> rngs(batch);
  std::vector<int> active;
  int chunk = -1;
  std::vector<Tally> tallies;  // of the chunk, when streaming

  auto load = [&](int slot, int trial) {
    Slot& s = slots[size_t(slot)];
    s.trial = trial;
    if (s.trial >= opt.trials) {
      s.trial = -1;
      return;
    }
    const InitialCondition ic = opt.starts.empty()
                                    ? trial_start(task, opt.seed, s.trial, opt.distribution)
                                    : opt.starts[size_t(s.trial) % opt.starts.size()];
    s.env->reset(ic);
    s.policy_rng.reseed(opt.seed, 0xA000000ULL + uint64_t(s.trial));
    s.noise_rng.reseed(opt.seed, 0xB000000ULL + uint64_t(s.trial));
    s.dq = DeltaQ{};
    s.result = TrialResult{};
    s.result.start = ic;
    policy.begin(slot);
  };
  for (;;) {
    if (opt.stop && opt.stop->load()) break;  // the result is marked stopped: no need to finish
    active.clear();
    for (int i = 0; i < batch; ++i)
      if (slots[i].trial >= 0) active.push_back(i);
    if (active.empty()) {
      if (fold && chunk >= 0) fold->add(chunk, std::move(tallies));
      // The next chunk, unless a stop was asked for.
      chunk = next_chunk.fetch_add(1);
      if (int64_t(chunk) * batch >= opt.trials) break;
      tallies.clear();
      tallies.resize(size_t(std::min<int64_t>(batch, opt.trials - int64_t(chunk) * batch)));
      for (int i = 0; i < batch; ++i) load(i, chunk * batch + i);
      continue;
    }
    for (size_t k = 0; k < active.size(); ++k) {
      Slot& s = slots[active[k]];
      auto o = s.env->observe();
      if (opt.keep_trajectories) {
        s.result.observations.insert(s.result.observations.end(), o[0].begin(), o[0].end());
        s.result.observations.insert(s.result.observations.end(), o[1].begin(), o[1].end());
      }
      float* p = obs.data() + k * 2 * kObsSize;
      for (int r = 0; r < 2; ++r)
        for (int j = 0; j < kObsSize; ++j) {
          float v = o[r][j];
          if (opt.state_noise > 0) v += float(opt.state_noise * s.noise_rng.normal());
          p[r * kObsSize + j] = v;
        }
      rngs[k] = s.policy_rng;
    }
    policy.at(active.data(), int(active.size()));
    policy.act(obs.data(), int(active.size()), rngs.data(), dec.data());
    for (size_t k = 0; k < active.size(); ++k) {
      Slot& s = slots[active[k]];
      s.policy_rng = rngs[k];
      Decision d = dec[k];
      if (opt.action_random > 0) {
        if (policy.controllers() == 1) {
          if (s.noise_rng.uniform() < opt.action_random) {
            const int joint = s.noise_rng.below(kJointActions);
            d.actions = {joint / kActions, joint % kActions};
          }
        } else {
          for (int r = 0; r < 2; ++r)
            if (s.noise_rng.uniform() < opt.action_random)
              d.actions[r] = s.noise_rng.below(kActions);
        }
      }
      if (policy.has_q()) {
        s.dq.add(d.max_q[0], d.max_q[1]);
        if (opt.keep_trajectories) s.result.q.push_back(d.max_q);
      }
      StepResult r = s.env->step(d.actions);
      if (r.terminated || r.truncated) {
        TrialResult& t = s.result;
        t.outcome = r.info.outcome;
        t.steps = s.env->steps();
        t.distance = s.env->total_distance();
        t.delta_q = s.dq.mean();
        t.wall_robot = r.info.wall_robot;
        t.wall = r.info.wall;
        if (opt.keep_trajectories) t.trajectory = s.env->trajectory();
        if (fold) {
          Tally& y = tallies[size_t(s.trial - chunk * batch)];
          y.outcome = t.outcome, y.steps = t.steps, y.delta_q = t.delta_q;
          if (opt.keep_failures > 0 && t.outcome != Outcome::Success)
            y.failed = std::make_unique<TrialResult>(std::move(t));
        } else
          results[size_t(s.trial)] = std::move(t);
        s.trial = -1;
      }
    }
  }
}

}  // namespace

EvalResult evaluate(const TaskConfig& task, const Policy& policy, const EvalOptions& opt) {
  if (opt.starts.empty())  // refused up front, not sampled forever
    if (auto why = start_distribution_problem(task, opt.distribution))
      throw InputError(std::string(name_of(opt.distribution)) + " starts cannot be drawn: " + *why);
  const auto t0 = std::chrono::steady_clock::now();
  EvalResult out;
  out.trials = opt.trials;
  out.seed = opt.seed;
  std::unique_ptr<Fold> fold;
  if (opt.keep_per_trial)
    out.per_trial.assign(size_t(opt.trials), TrialResult{});
  else
    fold = std::make_unique<Fold>(opt.keep_failures);
  int threads =
      opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(
      1, std::min(threads, (opt.trials + std::max(1, opt.batch) - 1) / std::max(1, opt.batch)));
  std::atomic<int> next{0};
  std::vector<std::unique_ptr<Policy>> copies;
  for (int i = 0; i < threads; ++i) copies.push_back(policy.clone());
  if (threads == 1) {
    run_worker(task, *copies[0], opt, next, out.per_trial, fold.get());
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i)
      pool.emplace_back(
          [&, i] { run_worker(task, *copies[i], opt, next, out.per_trial, fold.get()); });
    for (auto& t : pool) t.join();
  }

  out.stopped = opt.stop && opt.stop->load();
  double steps_success = 0;
  RunningMeanStd dq;
  if (fold) {
    out.success = fold->success, out.wall = fold->wall, out.timeout = fold->timeout;
    steps_success = fold->steps_success;
    dq = fold->dq;
    out.failed_index = std::move(fold->failed_index);
    out.failed = std::move(fold->failed);
  }
  for (const auto& t : out.per_trial) {
    if (t.outcome == Outcome::Success) {
      ++out.success;
      steps_success += t.steps;
    } else if (t.outcome == Outcome::Wall) {
      ++out.wall;
    } else {
      ++out.timeout;
    }
    dq.add(t.delta_q);
  }
  out.success_rate = opt.trials ? double(out.success) / opt.trials : 0;
  if (out.success) out.mean_steps_success = steps_success / out.success;
  if (policy.has_q() && policy.controllers() == 2 && opt.trials > 0) {
    const MeanStd m = dq.get();
    out.delta_q_mean = m.mean;
    out.delta_q_std = m.std;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {
// A start's name less the ": wall (...)" or ": timeout (...)" that
// failed_trials gave it, so a failures file run again is not named twice.
std::string without_outcome(const std::string& name) {
  static const std::regex suffix(
      R"(( \(trial \d+\))?: (wall \(robot \d, [^()]*, step \d+\)|timeout \(\d+ steps\))$)");
  return std::regex_replace(name, suffix, "");
}
}  // namespace

std::vector<Preset> failed_trials(const EvalResult& r, const std::vector<std::string>& names,
                                  const std::string& label) {
  std::vector<Preset> out;
  const bool streamed = r.per_trial.empty();
  const size_t n = streamed ? r.failed.size() : r.per_trial.size();
  for (size_t k = 0; k < n; ++k) {
    const size_t i = streamed ? size_t(r.failed_index[k]) : k;
    const TrialResult& t = streamed ? r.failed[k] : r.per_trial[k];
    if (t.outcome == Outcome::Success || t.outcome == Outcome::Running) continue;
    std::string name = names.empty() ? label + " trial " + std::to_string(i)
                                     : without_outcome(names[i % names.size()]);
    if (!names.empty() && r.per_trial.size() > names.size())
      name += " (trial " + std::to_string(i) + ")";
    name += ": ";
    name += outcome_name(t.outcome);
    if (t.outcome == Outcome::Wall)
      name += " (robot " + std::to_string(t.wall_robot + 1) + ", " + wall_name(t.wall) + ", step " +
              std::to_string(t.steps) + ")";
    else
      name += " (" + std::to_string(t.steps) + " steps)";
    out.push_back({name, t.start});
  }
  return out;
}

std::string eval_json(const EvalResult& r, const std::vector<std::string>& names) {
  nlohmann::ordered_json j;
  j["trials"] = r.trials;
  j["seed"] = r.seed;
  j["success_rate"] = r.success_rate;
  j["outcomes"] = {{"success", r.success}, {"wall", r.wall}, {"timeout", r.timeout}};
  if (r.mean_steps_success) j["mean_steps_success"] = *r.mean_steps_success;
  if (r.delta_q_mean) j["delta_q"] = {{"mean", *r.delta_q_mean}, {"std", *r.delta_q_std}};
  if (!names.empty()) {
    nlohmann::ordered_json cases = nlohmann::ordered_json::array();
    for (size_t i = 0; i < r.per_trial.size(); ++i) {
      const auto& t = r.per_trial[i];
      nlohmann::ordered_json c;
      c["name"] = names[i % names.size()];
      c["outcome"] = outcome_name(t.outcome);
      c["steps"] = t.steps;
      c["distance"] = t.distance;
      if (r.delta_q_mean) c["delta_q"] = t.delta_q;
      if (t.outcome == Outcome::Wall) {
        c["wall_robot"] = t.wall_robot + 1;
        c["wall"] = wall_name(t.wall);
      }
      cases.push_back(c);
    }
    j["cases"] = cases;
  }
  j["seconds"] = r.seconds;
  return j.dump();
}

std::string eval_report_json(const EvalResult& r, const EvalSetup& setup) {
  auto j = nlohmann::ordered_json::parse(eval_json(r, setup.names));
  if (setup.members > 0) j["members"] = setup.members;
  if (setup.models.empty())
    j["model"] = setup.policy;
  else if (setup.models.size() == 1)
    j["model"] = setup.models[0];
  else
    for (const std::string& m : setup.models) j["model"].push_back(m);
  if (setup.partnered) {
    j["controllers"] = {{"robot1", setup.robot1}, {"robot2", setup.robot2}};
    j["partner"] = {{"controller", setup.partner_controller},
                    {"robot", setup.partner_robot},
                    {"epsilon", setup.partner_epsilon}};
  }
  j["starts"] = setup.starts;
  if (setup.drawn()) {
    const Interval iv = wilson_interval(r.success, r.trials);
    j["success_interval95"] = {iv.lo, iv.hi};
  }
  j["state_noise"] = setup.state_noise;
  j["action_random"] = setup.action_random;
  if (setup.has_failures)
    j["failures"] = {{"file", setup.failures_file},
                     {"count", setup.failures_count},
                     {"written", setup.failures_written}};
  return j.dump();
}

}  // namespace rodcarry
