#include "app/commands.h"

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

std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app) {
  std::vector<std::unique_ptr<Command>> out;
  out.push_back(make_train(app));
  out.push_back(make_eval(app));
  out.push_back(make_render(app));
  out.push_back(make_bench(app));
  out.push_back(make_config(app));
  return out;
}

}  // namespace rodcarry
