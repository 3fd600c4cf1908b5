#include "core/sim/assets.h"

#include <toml++/toml.h>

#include <cstdlib>
#include <filesystem>

#include "core/sim/error.h"
#include "core/sim/files.h"

#ifndef RODCARRY_SOURCE_ASSETS
#define RODCARRY_SOURCE_ASSETS "assets"
#endif

namespace rodcarry {

std::string asset_path(const std::string& relative) {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("RODCARRY_ASSETS")) return (fs::path(env) / relative).string();
  fs::path src = fs::path(RODCARRY_SOURCE_ASSETS) / relative;
  if (fs::exists(src)) return src.string();
  return (fs::path("assets") / relative).string();
}

std::string shipped_model(Algo algo, ModelRole role) {
  namespace fs = std::filesystem;
  const std::string index = asset_path("models/index.toml");
  const std::string text = read_file(index, 1 << 16, "model index");
  toml::table root;
  try {
    root = toml::parse(text, index);
  } catch (const toml::parse_error& e) {
    throw InputError("model index " + index + ": " + std::string(e.description()));
  }
  const char* section = role == ModelRole::Default ? "default" : "one_training";
  const auto entry = root[section][name_of(algo)].value<std::string>();
  if (!entry || entry->empty())
    throw InputError("model index " + index + ": no [" + section + "] " + name_of(algo) +
                     " entry (a model folder relative to the index)");
  return (fs::path(index).parent_path() / *entry).lexically_normal().string();
}

}  // namespace rodcarry
