#include "app/commands.h"

#include <torch/torch.h>

#include <csignal>
#include <cstdio>
#include <map>

#include "core/learn/dqn.h"
#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/sim/error.h"
#include "core/sim/parse.h"
#include "core/sim/partner.h"
#include "core/sim/presets.h"

namespace rodcarry {

std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
void on_signal(int) { stop_requested() = true; }

std::string range_text(double lo, double hi) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g]", lo, hi);
  return buf;
}
}  // namespace

void install_signal_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);  // also undoes the SIG_IGN a background job starts with
  sigaction(SIGTERM, &sa, nullptr);
  // A closed terminal (SIGHUP) stops cleanly too, unless the job was started
  // to outlive it (nohup leaves SIGHUP ignored, and so does this).
  struct sigaction hup = {};
  if (sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler != SIG_IGN)
    sigaction(SIGHUP, &sa, nullptr);
  signal(SIGPIPE,
         SIG_IGN);  // a video's ffmpeg that dies is an error to report, not a reason to die
}

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const auto v = parse_double(text);
        if (!v || *v < lo || *v > hi)
          return "'" + text + "' is not a number in " + range_text(lo, hi);
        return "";
      },
      "NUMBER in " + range_text(lo, hi));
}

CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const auto v = parse_integer<long long>(text);
        if (!v || *v < lo || *v > hi)
          return "'" + text + "' is not an integer in [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]";
        return "";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!parse_integer<unsigned long long>(text))
          return "'" + text + "' is not an integer in [0, 18446744073709551615]";
        return "";
      },
      "SEED");
}

CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "an empty value is not accepted" : "";
      },
      "");
}

void ConfigFlags::add_to(CLI::App* sub) {
  sub->add_option("--config", file, "TOML config file (every key: docs/config.md)")
      ->check(non_empty());
  sub->add_option("--set", sets, "override one config key, key=value (repeatable)");
}

Config ConfigFlags::resolve() const {
  Config c = file.empty() ? Config{} : load_config(file);
  for (const auto& s : sets) apply_override(c, s);
  validate(c);
  return c;
}

void RunFlags::add_to(CLI::App* sub) {
  sub->add_option("--starts", starts,
                  "start distribution of random starts: paper (default) | any | tight")
      ->check(non_empty());
  sub->add_option("--state-noise", state_noise, "σ of Gaussian noise on every controller input")
      ->check(number_in(0, 10));
  sub->add_option("--action-random", action_random,
                  "probability that a controller takes a uniformly random action")
      ->check(number_in(0, 1));
}

void RunFlags::apply(EvalOptions& options) const {
  options.distribution = parse_or_throw<StartDistribution>(starts, "--starts");
  options.state_noise = state_noise;
  options.action_random = action_random;
}

std::unique_ptr<Policy> make_policy(const std::vector<std::string>& models,
                                    const std::string& policy, const TaskConfig& task) {
  if (models.empty() && policy.empty()) throw InputError("give --model PATH or --policy random");
  if (models.size() > size_t(kMaxMembers))  // before loading any of them
    throw InputError("--model is given " + std::to_string(models.size()) +
                     " times: an ensemble has at most " + std::to_string(kMaxMembers) +
                     " networks");
  // One thread each for torch and OpenBLAS per evaluation thread: every core
  // is used without oversubscription, and the numbers do not depend on the
  // machine's core count (core/learn/dqn.h).
  pin_blas_threads();
  torch::set_num_threads(1);
  if (models.empty() && policy == "scripted") return std::make_unique<ScriptedPolicy>(task);
  if (models.empty()) return std::make_unique<RandomPolicy>();
  std::vector<LoadedModel> loaded;
  std::map<std::string, std::string> seen;  // fingerprint -> the first --model with it
  for (const std::string& m : models) {
    loaded.push_back(load_model(m));
    if (models.size() < 2) continue;
    const std::string fingerprint = model_fingerprint(m);
    if (const auto [it, added] = seen.emplace(fingerprint, m); !added)
      std::fprintf(stderr,
                   "note: --model %s is the same model as --model %s (fingerprint %s): the "
                   "ensemble counts it twice\n",
                   m.c_str(), it->second.c_str(), fingerprint.c_str());
  }
  return std::make_unique<ModelPolicy>(ensemble_of(std::move(loaded), models),
                                       task);  // one model: itself
}

std::string policy_label(const Policy& policy) {
  const auto* m = dynamic_cast<const ModelPolicy*>(&policy);
  const int members = m ? m->meta().members : 1;
  return policy.name() + (members > 1 ? " (an ensemble of " + std::to_string(members) + ")" : "");
}

std::unique_ptr<Policy> make_policy(const std::string& model, const std::string& policy,
                                    const TaskConfig& task) {
  return make_policy(model.empty() ? std::vector<std::string>{} : std::vector<std::string>{model},
                     policy, task);
}

const char* const kPartnerAccepted = "same, scripted, random, or a model or run directory";

void PartnerSpec::add_to(CLI::App* sub) {
  sub->add_option("--partner", partner,
                  "who drives the other robot: same (default: the model drives both), scripted, "
                  "random, or another model or run directory (its controller of that robot)")
      ->check(non_empty());
  sub->add_option("--partner-robot", robot, "the robot the partner drives: 1 or 2 (default 2)")
      ->check(CLI::IsMember({1, 2}));
  sub->add_option("--partner-epsilon", epsilon,
                  "probability that the partner takes a uniformly random action at a step "
                  "(default 0)")
      ->check(number_in(0, 1));
}

std::unique_ptr<Policy> make_controller(const std::string& what, const TaskConfig& task,
                                        const std::string& flag) {
  if (what == "scripted") return std::make_unique<ScriptedPolicy>(task);
  if (what == "random") return std::make_unique<RandomPolicy>();
  try {
    return make_policy(what, "", task);
  } catch (const InputError& e) {
    // load_model's message names the path; say which flag gave it and what it takes.
    std::string why = e.what();
    const std::string prefix = "model " + what + ": ";
    if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
    throw InputError(flag + " " + what + ": " + why + " (accepted: " + kPartnerAccepted + ")");
  }
}

std::unique_ptr<Policy> with_partner(std::unique_ptr<Policy> policy, const PartnerSpec& p,
                                     const TaskConfig& task) {
  if (p.is_default()) return policy;
  if (p.robot != 1 && p.robot != 2)
    throw InputError("--partner-robot " + std::to_string(p.robot) + ": accepted: 1 or 2");
  std::unique_ptr<Policy> partner =
      p.partner == "same" ? policy->clone() : make_controller(p.partner, task, "--partner");
  std::array<double, 2> eps{0, 0};
  eps[size_t(p.robot - 1)] = p.epsilon;
  if (p.robot == 2) return std::make_unique<PairPolicy>(std::move(policy), std::move(partner), eps);
  return std::make_unique<PairPolicy>(std::move(partner), std::move(policy), eps);
}

std::string controller_name(const std::string& what) {
  if (what == "scripted" || what == "random") return what;
  return resolve_model_dir(what);
}

InitialCondition checked_pose(const std::string& pose, const TaskConfig& task) {
  const InitialCondition ic = parse_pose(pose);
  if (auto problem = check_start(task, ic))
    throw InputError("--pose " + pose + ": " + problem->message);
  return ic;
}

std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app) {
  std::vector<std::unique_ptr<Command>> out;
  out.push_back(make_gui(app));
  out.push_back(make_train(app));
  out.push_back(make_eval(app));
  out.push_back(make_render(app));
  out.push_back(make_bench(app));
  out.push_back(make_config(app));
  out.push_back(make_reproduce(app));
  out.push_back(make_sweep(app));
  out.push_back(make_ensemble(app));
  return out;
}

}  // namespace rodcarry
