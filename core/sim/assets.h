#pragma once
// The shipped assets: where they live and which model is each learner's
// default (assets/models/index.toml).
#include <string>

#include "core/sim/config.h"

namespace rodcarry {

// Where the shipped assets live: $RODCARRY_ASSETS, else the source tree's
// assets/ (compiled in), else assets/ beside the working directory.
std::string asset_path(const std::string& relative);

// The model index's sections: each learner's default model, and the
// one-member trainings that reproduce --budget quick measures.
enum class ModelRole { Default, OneTraining };

// The path of `algo`'s model in `role`, read from assets/models/index.toml;
// throws InputError naming the index and the missing or malformed entry.
std::string shipped_model(Algo algo, ModelRole role = ModelRole::Default);

}  // namespace rodcarry
