// rodcarry: one binary, one subcommand per job (SPEC §4). Each subcommand
// parses its flags, builds core objects and prints results; the work itself
// lives in core/.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  using namespace rodcarry;
  CLI::App app{"rodcarry: two robots carry a rod through a doorway, learned with decentralized DQN"};
  app.require_subcommand(1);
  app.fallthrough(false);
  std::vector<std::unique_ptr<Command>> commands = make_commands(app);

  // `rodcarry` alone, or with gui flags only, is `rodcarry gui`.
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || (args[0].size() > 1 && args[0][0] == '-' && args[0] != "-h" && args[0] != "--help"))
    args.insert(args.begin(), "gui");
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments reversed
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    if (msg.empty()) msg = e.get_name();
    std::fprintf(stderr, "rodcarry: %s (see rodcarry --help)\n", msg.c_str());
    return 2;
  }

  try {
    for (auto& c : commands)
      if (c->parsed()) return c->run();
  } catch (const InputError& e) {
    std::fprintf(stderr, "rodcarry: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rodcarry: internal error: %s\n", e.what());
    return 1;
  }
  return 2;
}
