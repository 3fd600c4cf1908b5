#include "core/learn/run_final.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/learn/model_policy.h"
#include "core/sim/evaluator.h"
#include "core/sim/files.h"
#include "core/sim/run_dir.h"

namespace rodcarry {

namespace fs = std::filesystem;

Selection::Selection(std::string run_dir, const Config& config, const std::atomic<bool>* stop)
    : dir_(std::move(run_dir)), config_(config), stop_(stop) {}

void Selection::load_recorded() {
  try {
    const auto j = nlohmann::json::parse(read_file(run_selection_path(dir_), 1 << 20, "selection"));
    best_rate_ = j.at("success_rate").get<double>();
    best_at_ = j.at("interactions").get<int64_t>();
  } catch (const std::exception&) {
  }
}

void Selection::validate(LoadedModel model, int64_t interactions,
                         const std::function<void(const std::string&)>& save_to, const Say& say) {
  const TrainConfig& t = config_.train;
  ModelPolicy policy(std::move(model), config_.task);
  EvalOptions opt;
  opt.trials = t.select_trials;
  opt.seed = uint64_t(t.select_seed);
  opt.distribution = t.starts;
  opt.stop = stop_;
  const EvalResult r = evaluate(config_.task, policy, opt);
  if (r.stopped) return;  // a signal: no verdict from a partial validation
  last_validated_ = interactions;
  last_rate_ = r.success_rate;
  const bool better = r.success_rate > best_rate_;
  if (better) {
    best_rate_ = r.success_rate;
    best_at_ = interactions;
    const std::string target = run_best_dir(dir_);
    const std::string staged = target + ".tmp." + std::to_string(::getpid());
    std::error_code ec;
    fs::remove_all(staged, ec);
    try {
      save_to(staged);
      nlohmann::ordered_json j;
      j["interactions"] = best_at_;
      j["success_rate"] = best_rate_;
      j["trials"] = t.select_trials;
      j["seed"] = t.select_seed;
      j["starts"] = name_of(t.starts);
      write_file_atomically((fs::path(staged) / "selection.json").string(), j.dump(2) + "\n");
      replace_directory(staged, target);
    } catch (...) {
      fs::remove_all(staged, ec);
      throw;
    }
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "validation at step %lld: greedy success %.3f on %d %s starts (seed %lld)%s",
                (long long)interactions, r.success_rate, t.select_trials, name_of(t.starts),
                (long long)t.select_seed, better ? ", best so far" : "");
  if (say) say(buf);
}

void add_lagged_snapshot(const std::string& run_dir, const std::string& staged, int64_t lag,
                         int64_t interactions, int k, int members, const Say& say) {
  const int64_t want = interactions - lag;
  const std::string who = members > 1 ? "member " + std::to_string(k + 1) + ": " : "";
  const std::string why = who + "train.ensemble_lag " + std::to_string(lag) + ": ";
  auto tell = [&](const std::string& s) {
    if (say) say(s);
  };
  bool any_old_enough = false;
  // The newest checkpoint old enough that loads; a damaged one is reported
  // and the next older is tried, as a resume does.
  for (const CheckpointDir& cp : list_checkpoints(run_dir)) {
    const int64_t n = checkpoint_interactions(cp.path);
    if (cp.final || n < 0 || n > want) continue;
    any_old_enough = true;
    try {
      std::vector<LoadedModel> parts;
      parts.push_back(load_model(staged));
      const std::string older = member_dir(cp.path, size_t(k), size_t(members));
      parts.push_back(load_model(older));
      LoadedModel e = ensemble_of(std::move(parts), {"final/", older});
      e.meta.trainings = 1;  // two snapshots of one training
      save_model(staged, e.meta, e.nets);
      const bool several = e.meta.members > 2;  // train.ensemble networks on each side
      tell((who.empty() ? "final/ is" : who + "its part of final/ is") + " the ensemble of the " +
           (several ? "final networks and those of " : "final network and the one of ") + older +
           " (" + std::to_string(n) + " interactions)");
      return;
    } catch (const InputError& err) {
      tell(why + std::string(err.what()) + "; trying the next older checkpoint");
    }
  }
  const std::string alone = who.empty() ? "so final/ is the final network alone"
                                        : "so its part of final/ is its final network alone";
  if (any_old_enough)
    tell(why + "none of the checkpoints that much older loads, " + alone);
  else
    tell(why + "no checkpoint is that much older than the final network (" +
         std::to_string(interactions) + " interactions), " + alone);
}

}  // namespace rodcarry
