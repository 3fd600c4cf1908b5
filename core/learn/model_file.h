#pragma once
// Model files (docs/design.md §7): a directory with `weights.pt`, the networks'
// weights as a name → tensor dictionary saved with torch::pickle_save (Python's
// torch.load reads it as a state dict; heterogeneous models prefix "robot1." /
// "robot2."), and `model.json` (algorithm, sizes, interactions, version). Each
// file is written atomically (core/sim/files.h).
#include <cstdint>
#include <string>
#include <vector>

#include "core/learn/q_network.h"
#include "core/sim/config.h"
#include "core/sim/drive.h"
#include "core/sim/learner_layout.h"

namespace rodcarry {

struct ModelMeta {
  Algo algorithm = Algo::Homogeneous;
  int obs_size = kObsSize;
  int actions = kActions;
  int hidden = kHidden;
  InputEncoding input = InputEncoding::Raw;  // model.json "input" (absent: raw)
  QHead head = QHead::Plain;                 // model.json "head" (absent: plain)
  int64_t interactions = 0;
  int64_t episodes = 0;
  double shaping = 0;  // Φ scale the model was trained with (to show Q on the paper's scale)
  double reward_scale =
      1;            // reward factor it was trained with: paper-scale Q = Q / reward_scale + Φ
  int members = 1;  // an ensemble's networks per controller: their mean Q decides (model.json
                    // "members", absent: 1)
  // Independent trainings its networks come from (model.json "trainings", absent: 1): a
  // run of train.members trainings, or `rodcarry ensemble` of several runs. The
  // model's interactions are each training's; all of them together are trainings × interactions.
  int trainings = 1;
  int version = 1;
};
// The model version this build writes and reads.
constexpr int kModelVersion = 1;
// Hidden widths a model file may declare.
constexpr int kMaxHidden = 4096;
// Members an ensemble model may have.
constexpr int kMaxMembers = 16;

// Actions of one network of an algorithm: 4, or 16 joint actions.
inline int network_actions(Algo a) { return LearnerLayout(a).actions(); }

// A fresh network of a model's shape (sizes, input encoding, head).
QNetwork network_for(const ModelMeta& meta);

// `nets` holds meta.members × network_count(algorithm) networks, member by
// member. Member 0's weights are stored as a single model's are; member m ≥ 1's
// names are prefixed "member<m>.", so a one-member file is a single model's file.
void save_model(const std::string& dir, const ModelMeta& meta, std::vector<QNetwork>& nets);

struct LoadedModel {
  ModelMeta meta;
  std::vector<QNetwork> nets;  // member by member (see save_model)
};

// `path` is a model directory, or a run directory (its final/ model).
// Throws InputError naming the path and what is wrong.
LoadedModel load_model(const std::string& path);

// The model directory `path` names: itself, or a run directory's final/.
std::string resolve_model_dir(const std::string& path);

// What a model directory holds, as 16 hex digits: a 64-bit FNV-1a hash of its
// model.json and weights.pt. A cached evaluation (a sweep's result.json, a
// reproduction's cells) records it, and is used again only while the model
// is the same (a rebuilt final/, say, is evaluated again). `path` as for
// load_model; throws InputError when a file is missing or unreadable.
std::string model_fingerprint(const std::string& path);

// An independent copy of a model's weights (for another thread or a snapshot).
LoadedModel copy_model(const LoadedModel& m);

// One ensemble of several models of the same algorithm, sizes, input, head,
// shaping and reward scale (their members in order; interactions and
// episodes are the first's). Throws InputError naming `names[i]` and the
// field that differs.
LoadedModel ensemble_of(std::vector<LoadedModel> models, const std::vector<std::string>& names);

}  // namespace rodcarry
