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
                                   "print the resolved configuration, or the key reference")) {
    sub_->add_flag("--reference", reference_, "print the Markdown table of every key");
    flags_.add_to(sub_);
  }
  int run() override {
    if (reference_)
      std::cout << config_reference();
    else
      std::cout << to_toml(flags_.resolve());
    return 0;
  }

 private:
  bool reference_ = false;
  ConfigFlags flags_;
};

}  // namespace

std::unique_ptr<Command> make_config(CLI::App& app) { return std::make_unique<ConfigCommand>(app); }

}  // namespace rodcarry
