// `rodcarry ensemble`: packs several models (runs of different seeds, say)
// into one model directory, so that the app, render and eval can load their
// ensemble as one model (docs/design.md §7).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/learn/model_file.h"
#include "core/sim/error.h"
#include "core/sim/files.h"

namespace rodcarry {
namespace {

namespace fs = std::filesystem;

class EnsembleCommand : public Command {
 public:
  explicit EnsembleCommand(CLI::App& app)
      : Command(app.add_subcommand("ensemble", "write the ensemble of several models as one model directory")) {
    sub_->add_option("--model", models_,
                     "a run directory (its final model) or a model directory; at least twice, their members in order")
        ->required()
        ->check(non_empty());
    sub_->add_option("--out", out_, "the model directory to write; it must not exist yet")
        ->required()
        ->check(non_empty());
  }

  int run() override {
    if (models_.size() < 2)
      throw InputError("--model is given once: an ensemble needs at least 2 models (accepted: 2 to " +
                       std::to_string(kMaxMembers) + " members in all)");
    // "DIR/" names DIR: the staging directory goes beside it, not inside.
    while (out_.size() > 1 && out_.back() == '/') out_.pop_back();
    std::error_code ec;
    if (fs::exists(fs::symlink_status(out_, ec)))
      throw InputError("--out " + out_ + " exists; accepted: a directory that does not exist yet");
    check_writable(out_);
    // Every model loads and they fit together before anything is written.
    std::vector<LoadedModel> loaded;
    nlohmann::ordered_json sources = nlohmann::ordered_json::array();
    for (const std::string& m : models_) {
      loaded.push_back(load_model(m));
      const ModelMeta& meta = loaded.back().meta;
      sources.push_back({{"model", m},
                         {"fingerprint", model_fingerprint(m)},
                         {"members", meta.members},
                         {"interactions", meta.interactions},
                         {"episodes", meta.episodes}});
    }
    LoadedModel e = ensemble_of(std::move(loaded), models_);
    // Written beside the target and renamed into place: a failure leaves no
    // half-written model under --out.
    const std::string staged = out_ + ".tmp." + std::to_string(::getpid());
    fs::remove_all(staged, ec);
    try {
      if (!fs::create_directory(staged, ec))
        throw InputError("--out " + out_ + ": cannot create a directory there (" + ec.message() + ")");
      save_model(staged, e.meta, e.nets);
      write_file_atomically((fs::path(staged) / "sources.json").string(),
                            nlohmann::ordered_json{{"sources", sources}}.dump(1) + "\n");
      fs::rename(staged, out_, ec);
      if (ec) throw IoError(out_ + ": cannot rename " + staged + " into place: " + ec.message());
    } catch (...) {
      std::error_code ignored;
      fs::remove_all(staged, ignored);
      throw;
    }
    std::printf("wrote %s: an ensemble of %d members (%s), from %zu models (sources.json lists them)\n", out_.c_str(),
                e.meta.members, name_of(e.meta.algorithm), models_.size());
    return 0;
  }

 private:
  std::vector<std::string> models_;
  std::string out_;
};

}  // namespace

std::unique_ptr<Command> make_ensemble(CLI::App& app) { return std::make_unique<EnsembleCommand>(app); }

}  // namespace rodcarry
