#include "app/reproduce/cells.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/interrupted.h"
#include "core/learn/model_file.h"
#include "core/sim/assets.h"
#include "core/sim/files.h"
#include "core/sim/presets.h"

namespace rodcarry::reproduce {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {
json to_json(const Cell& c) {
  json j = {{"trials", c.trials},   {"success", c.success},   {"wall", c.wall},
            {"timeout", c.timeout}, {"success_rate", c.rate}, {"seconds", c.seconds}};
  if (std::isfinite(c.mean_steps)) j["mean_steps_success"] = c.mean_steps;
  if (std::isfinite(c.dq_mean)) j["delta_q"] = {{"mean", c.dq_mean}, {"std", c.dq_std}};
  if (!c.cases.empty()) {
    json cases = json::array();
    for (const auto& r : c.cases) {
      json x = {{"outcome", r.outcome}, {"steps", r.steps}, {"distance", r.distance}};
      if (std::isfinite(r.delta_q)) x["delta_q"] = r.delta_q;
      cases.push_back(x);
    }
    j["cases"] = cases;
  }
  return j;
}

Cell from_json(const json& j) {
  Cell c;
  c.trials = j.at("trials");
  c.success = j.at("success");
  c.wall = j.at("wall");
  c.timeout = j.at("timeout");
  c.rate = j.at("success_rate");
  c.seconds = j.at("seconds");
  if (j.contains("mean_steps_success")) c.mean_steps = j["mean_steps_success"];
  if (j.contains("delta_q")) c.dq_mean = j["delta_q"]["mean"], c.dq_std = j["delta_q"]["std"];
  if (j.contains("cases"))
    for (const auto& x : j["cases"]) {
      CaseRow r;
      r.outcome = x.at("outcome");
      r.steps = x.at("steps");
      r.distance = x.at("distance");
      if (x.contains("delta_q")) r.delta_q = x["delta_q"];
      c.cases.push_back(r);
    }
  return c;
}
}  // namespace

CellCache::CellCache(std::string dir, int trials, uint64_t seed, TaskConfig task)
    : dir_(std::move(dir)), trials_(trials), seed_(seed), task_(task) {}

namespace {
// What a controller is, for the cache: a model's fingerprint, or its word.
std::string fingerprint_of(const std::string& controller) {
  if (controller == "scripted" || controller == "random" || controller == "same") return controller;
  return model_fingerprint(controller);
}
}  // namespace

Cell CellCache::get(const CellKey& key) {
  char name[320];
  std::string partner;
  if (!key.partner.empty()) {
    char eps[32];
    std::snprintf(eps, sizeof eps, "_eps%.2f", key.partner_epsilon);
    partner = eps;
  }
  std::snprintf(name, sizeof name, "%s%s_%s_sigma%.2f_p%.2f_%s_n%d_seed%llu.json", key.tag.c_str(),
                partner.c_str(), name_of(key.starts), key.sigma, key.p,
                key.presets ? "cases" : "random", key.presets ? 9 : trials_,
                (unsigned long long)seed_);
  const fs::path file = fs::path(dir_) / name;
  const std::string model =
      fingerprint_of(key.model) + (key.partner.empty() ? "" : "+" + fingerprint_of(key.partner));
  std::error_code ec;
  if (fs::is_regular_file(file, ec)) {
    try {
      const json j = json::parse(read_file(file.string(), 1 << 20, "cell"));
      // A cell of another model in the same place (a rebuilt final/, a
      // retrained run; or none recorded, by an older build) is evaluated again.
      if (j.contains("model") && j["model"].get<std::string>() == model) {
        Cell c = from_json(j);
        ++cached_;
        return c;
      }
    } catch (const std::exception&) {
      // a damaged cache entry is evaluated again
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<Policy> policy = make_controller(key.model, task_, "model");
  if (!key.partner.empty())
    policy =
        with_partner(std::move(policy), PartnerSpec{key.partner, 2, key.partner_epsilon}, task_);
  EvalOptions opt;
  opt.trials = trials_;
  opt.seed = seed_;
  opt.distribution = key.starts;
  opt.state_noise = key.sigma;
  opt.action_random = key.p;
  opt.stop = &stop_requested();
  if (key.presets) {
    const auto cases = load_presets(asset_path("presets/cases.toml"), task_);
    opt.trials = int(cases.size());
    for (const auto& x : cases) opt.starts.push_back(x.start);
  }
  const EvalResult r = evaluate(task_, *policy, opt);
  if (r.stopped) throw Interrupted("reproduce: interrupted; rerun the same command to continue");
  Cell c;
  c.trials = r.trials;
  c.success = r.success;
  c.wall = r.wall;
  c.timeout = r.timeout;
  c.rate = r.success_rate;
  c.mean_steps = r.mean_steps_success.value_or(NAN);
  const bool decentralized = policy->controllers() == 2;
  if (decentralized) {
    c.dq_mean = r.delta_q_mean.value_or(NAN);
    c.dq_std = r.delta_q_std.value_or(NAN);
  }
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (key.presets)
    for (const auto& t : r.per_trial)
      c.cases.push_back(
          {outcome_name(t.outcome), t.steps, t.distance, decentralized ? t.delta_q : NAN});
  json out = to_json(c);
  out["model"] = model;
  write_file_atomically(file.string(), out.dump(1) + "\n");
  ++run_;
  std::printf("[eval] %-28s %s starts  sigma %.1f  p %.1f  %s: success %.3f (%.1f s)\n",
              key.tag.c_str(), name_of(key.starts), key.sigma, key.p,
              key.presets ? "9 cases" : (std::to_string(trials_) + " trials").c_str(), c.rate,
              c.seconds);
  std::fflush(stdout);
  return c;
}

}  // namespace rodcarry::reproduce
