#pragma once
// The subcommands of `rodcarry`. Each registers its flags on the CLI11 app and
// runs when parsed; bad input throws InputError (exit 2), a failure of the
// machine (a full disk) IoError (exit 1).
#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "core/sim/config.h"
#include "core/sim/evaluator.h"

namespace rodcarry {

class Command {
 public:
  explicit Command(CLI::App* sub) : sub_(sub) {}
  virtual ~Command() = default;
  bool parsed() const { return sub_->parsed(); }
  virtual int run() = 0;

 protected:
  CLI::App* sub_;
};

// Set by SIGINT / SIGTERM (handlers installed first thing in main): every
// long-running command stops cleanly when it sees it.
std::atomic<bool>& stop_requested();
void install_signal_handlers();

// Strict validators for flags: the whole text must be a finite number in the
// range (integers: no fraction, no overflow); strings must not be empty.
CLI::Validator number_in(double lo, double hi);
CLI::Validator integer_in(long long lo, long long hi);
CLI::Validator seed_value();  // any unsigned 64-bit integer
CLI::Validator non_empty();

// --config FILE and --set key=value, shared by the subcommands that take them.
struct ConfigFlags {
  std::string file;
  std::vector<std::string> sets;
  void add_to(CLI::App* sub);
  Config resolve() const;
};

// --model PATH or --policy random|scripted as an evaluation policy (one torch thread
// per evaluation thread, so both cores are used without oversubscription).
std::unique_ptr<Policy> make_policy(const std::string& model, const std::string& policy,
                                    const TaskConfig& task);
// The policy's name for titles and reports: "homogeneous", "homogeneous (an ensemble of 2)".
std::string policy_label(const Policy& policy);
// Several models: their ensemble (core/learn/model_file.h, ensemble_of); one: that model.
std::unique_ptr<Policy> make_policy(const std::vector<std::string>& models,
                                    const std::string& policy, const TaskConfig& task);

// Cross-play (core/sim/partner.h): --partner, --partner-robot, --partner-epsilon.
struct PartnerSpec {
  std::string partner = "same";  // same | scripted | random | a model or run directory
  int robot = 2;                 // the robot the partner drives (1 or 2)
  double epsilon = 0;            // the probability that it acts at random at a step
  // No partner of its own: the model drives both robots, as without the flags.
  bool is_default() const { return partner == "same" && epsilon == 0; }
  void add_to(CLI::App* sub);
};
// What --partner accepts, for messages.
extern const char* const kPartnerAccepted;
// A controller by what a user names it: scripted, random, or a model or run
// directory. Throws InputError "<flag> <what>: <why> (accepted: ...)".
std::unique_ptr<Policy> make_controller(const std::string& what, const TaskConfig& task,
                                        const std::string& flag);
// `policy` with robot p.robot handed to the partner (PairPolicy); `policy`
// itself when p is the default. Throws InputError for a bad partner.
std::unique_ptr<Policy> with_partner(std::unique_ptr<Policy> policy, const PartnerSpec& p,
                                     const TaskConfig& task);
// How a controller is named in a report or the JSON: "random", "scripted",
// or its model directory.
std::string controller_name(const std::string& what);

// A --pose, parsed and checked like a random start.
InitialCondition checked_pose(const std::string& pose, const TaskConfig& task);

// --starts, --state-noise and --action-random: how eval and render run a
// policy (the same flags, the same meaning).
struct RunFlags {
  std::string starts = "paper";
  double state_noise = 0, action_random = 0;
  void add_to(CLI::App* sub);
  void apply(EvalOptions& options) const;
};

std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app);

std::unique_ptr<Command> make_eval(CLI::App& app);
std::unique_ptr<Command> make_bench(CLI::App& app);
std::unique_ptr<Command> make_config(CLI::App& app);
std::unique_ptr<Command> make_train(CLI::App& app);
std::unique_ptr<Command> make_render(CLI::App& app);
std::unique_ptr<Command> make_gui(CLI::App& app);
std::unique_ptr<Command> make_reproduce(CLI::App& app);
std::unique_ptr<Command> make_sweep(CLI::App& app);
std::unique_ptr<Command> make_ensemble(CLI::App& app);

}  // namespace rodcarry
