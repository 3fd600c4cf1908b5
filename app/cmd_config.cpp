// `rodcarry config`: prints the resolved configuration as TOML (a starting
// point for --config), or the reference table of every key (docs/config.md).
#include <iostream>

#include "app/commands.h"

namespace rodcarry {
namespace {

class ConfigCommand : public Command {
 public:
  explicit ConfigCommand(CLI::App& app)
      : Command(app.add_subcommand("config",
                                   "print the resolved configuration (every key with the value a "
                                   "learner uses), or the key reference")) {
    sub_->add_flag("--reference", reference_, "print the Markdown table of every key");
    sub_->add_option("--algo", algo_,
                     "the learner whose values to print: homogeneous | heterogeneous | "
                     "centralized (default: train.algo of the config)")
        ->check(non_empty());
    flags_.add_to(sub_);
  }
  int run() override {
    if (reference_)
      std::cout << config_reference();
    else {
      Config c = flags_.resolve();
      if (!algo_.empty()) {
        c.train.algo = parse_or_throw<Algo>(algo_, "--algo");
        validate(c);
      }
      std::cout << to_toml(c);
    }
    return 0;
  }

 private:
  bool reference_ = false;
  std::string algo_;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_config(CLI::App& app) { return std::make_unique<ConfigCommand>(app); }

}  // namespace rodcarry
