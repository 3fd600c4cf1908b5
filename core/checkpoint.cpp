#include "core/checkpoint.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/atomic_file.h"
#include "core/error.h"

namespace rodcarry {

namespace fs = std::filesystem;

int network_count(const std::string& algorithm) { return algorithm == "heterogeneous" ? 2 : 1; }

namespace {
std::string prefix(const ModelMeta& m, size_t i) {
  return network_count(m.algorithm) == 2 ? "robot" + std::to_string(i + 1) + "." : "";
}
}  // namespace

void save_model(const std::string& dir, const ModelMeta& meta, std::vector<QNetwork>& nets) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the model directory: " + ec.message());
  c10::Dict<std::string, at::Tensor> dict;
  for (size_t i = 0; i < nets.size(); ++i)
    for (const auto& p : nets[i]->named_parameters())
      dict.insert(prefix(meta, i) + p.key(), p.value().detach().clone());
  const std::vector<char> bytes = torch::pickle_save(dict);
  write_file_atomically((fs::path(dir) / "weights.pt").string(), std::string(bytes.begin(), bytes.end()));
  nlohmann::ordered_json j;
  j["algorithm"] = meta.algorithm;
  j["obs_size"] = meta.obs_size;
  j["actions"] = meta.actions;
  j["hidden"] = meta.hidden;
  j["interactions"] = meta.interactions;
  j["episodes"] = meta.episodes;
  j["shaping"] = meta.shaping;
  j["reward_scale"] = meta.reward_scale;
  j["version"] = meta.version;
  write_file_atomically((fs::path(dir) / "model.json").string(), j.dump(2) + "\n");
}

LoadedModel load_model(const std::string& path) {
  fs::path dir(path);
  if (!fs::exists(dir)) throw InputError("model " + path + ": no such file or directory");
  if (fs::exists(dir / "final" / "model.json")) dir /= "final";
  if (!fs::exists(dir / "model.json"))
    throw InputError("model " + path + ": not a model or run directory (no model.json)");
  LoadedModel m;
  try {
    std::ifstream in(dir / "model.json");
    const auto j = nlohmann::json::parse(in);
    m.meta.algorithm = j.at("algorithm").get<std::string>();
    m.meta.obs_size = j.at("obs_size").get<int>();
    m.meta.actions = j.at("actions").get<int>();
    m.meta.hidden = j.at("hidden").get<int>();
    m.meta.interactions = j.at("interactions").get<int64_t>();
    m.meta.episodes = j.value("episodes", int64_t(0));
    m.meta.shaping = j.value("shaping", 0.0);
    m.meta.reward_scale = j.value("reward_scale", 1.0);
    if (!(m.meta.reward_scale > 0)) throw std::runtime_error("reward_scale must be positive");
    m.meta.version = j.at("version").get<int>();
  } catch (const std::exception& e) {
    throw InputError("model " + path + ": model.json is malformed (" + std::string(e.what()) + ")");
  }
  const std::string& a = m.meta.algorithm;
  if (a != "homogeneous" && a != "heterogeneous" && a != "centralized")
    throw InputError("model " + path + ": unknown algorithm '" + a + "'");
  const int want_actions = a == "centralized" ? 16 : 4;
  if (m.meta.obs_size != 18 || m.meta.actions != want_actions)
    throw InputError("model " + path + ": " + a + " model has obs_size " + std::to_string(m.meta.obs_size) +
                     " and " + std::to_string(m.meta.actions) + " actions; expected 18 and " +
                     std::to_string(want_actions));
  std::ifstream in(dir / "weights.pt", std::ios::binary);
  if (!in) throw InputError("model " + path + ": weights.pt is missing");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  c10::IValue loaded;
  try {
    loaded = torch::pickle_load(bytes);
  } catch (const std::exception&) {
    throw InputError("model " + path + ": weights.pt is truncated or not a tensor dictionary");
  }
  if (!loaded.isGenericDict()) throw InputError("model " + path + ": weights.pt is not a tensor dictionary");
  const auto dict = loaded.toGenericDict();
  for (int i = 0; i < network_count(a); ++i) {
    QNetwork net(m.meta.obs_size, m.meta.actions, m.meta.hidden);
    torch::NoGradGuard g;
    for (auto& p : net->named_parameters()) {
      const std::string key = prefix(m.meta, size_t(i)) + p.key();
      auto it = dict.find(key);
      if (it == dict.end()) throw InputError("model " + path + ": weights.pt lacks '" + key + "'");
      if (!it->value().isTensor()) throw InputError("model " + path + ": '" + key + "' is not a tensor");
      const at::Tensor t = it->value().toTensor();
      if (t.sizes() != p.value().sizes())
        throw InputError("model " + path + ": '" + key + "' has the wrong shape");
      p.value().copy_(t);
    }
    net->eval();
    m.nets.push_back(net);
  }
  return m;
}

}  // namespace rodcarry
