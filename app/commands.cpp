#include "app/commands.h"

#include <dlfcn.h>

#include "core/error.h"
#include "core/model_policy.h"
#include "core/presets.h"

namespace rodcarry {

void ConfigFlags::add_to(CLI::App* sub) {
  sub->add_option("--config", file, "TOML config file (every key: docs/config.md)");
  sub->add_option("--set", sets, "override one config key, key=value (repeatable)");
}

Config ConfigFlags::resolve() const {
  Config c = file.empty() ? Config{} : load_config(file);
  for (const auto& s : sets) apply_override(c, s);
  validate(c);
  return c;
}

std::unique_ptr<Policy> make_policy(const std::string& model, const std::string& policy, const TaskConfig& task) {
  if (model.empty() && policy.empty()) throw InputError("give --model PATH or --policy random");
  torch::set_num_threads(1);
  if (!model.empty()) return std::make_unique<ModelPolicy>(load_model(model), task);
  return std::make_unique<RandomPolicy>();
}

void single_threaded_blas() {
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
}

InitialCondition checked_pose(const std::string& pose, const TaskConfig& task) {
  const InitialCondition ic = parse_pose(pose);
  if (auto problem = check_start(task, ic)) throw InputError("--pose " + pose + ": " + problem->message);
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
  return out;
}

}  // namespace rodcarry
