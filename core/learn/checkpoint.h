#pragma once
// Checkpoints (docs/design.md §7), read and written here. One trainer's is
// Trainer::save_checkpoint / load_checkpoint (core/learn/trainer.h, defined in
// checkpoint.cpp): its model (core/learn/model_file.h), trainer.pt (LibTorch
// archives: target networks, Adam, the online networks when averaging),
// trainer.json (counters, RNG, the resolved config, the episodes in flight)
// and memory<l>.bin (the replay memories). A run's checkpoint of several
// members holds each member's in member<k>/ and, at its top, their
// ensemble's model. Where checkpoints are in a run: core/sim/run_dir.h.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/model_file.h"
#include "core/learn/trainer.h"

namespace rodcarry {

// Every member from checkpoint `cp`; true when every load is exact. Throws
// what Trainer::load_checkpoint throws (the members are then partly loaded).
bool load_members(std::vector<std::unique_ptr<Trainer>>& members, const std::string& cp);

// The ensemble of the members' models, as a run of several members makes its
// model: their interaction count (every member's) and their episodes together.
LoadedModel members_ensemble(std::vector<LoadedModel> parts);

// Writes checkpoint `target` of run `run_dir` from `members`, staged beside
// it and put in place whole (core/sim/files.h replace_directory): each
// member's trainer state, `adjust(dir, k)` (when given) changing member k's
// staged model, then the members' ensemble at the top. Only this newest
// checkpoint keeps the replay memories (they are large): an older one still
// resumes, with a refilled memory.
void write_checkpoint(std::vector<std::unique_ptr<Trainer>>& members, const std::string& run_dir,
                      const std::string& target,
                      const std::function<void(const std::string&, int)>& adjust = nullptr);

}  // namespace rodcarry
