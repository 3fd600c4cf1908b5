// Model files (core/learn/model_file.h): a damaged or inconsistent weights.pt
// is refused with a message naming what is wrong, never loaded as something else.
#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "core/learn/model_file.h"
#include "core/learn/model_policy.h"
#include "core/learn/run.h"
#include "core/learn/sweep.h"
#include "core/learn/trainer.h"
#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/shaping.h"
#include "core/sim/starts.h"
#include "tests/learn_test_util.h"
#include "tests/scratch.h"

using namespace rodcarry;
using namespace rodcarry::test_util;

TEST(Model, SaveLoadRoundTripGivesTheSameQValues) {
  Trainer t(small(Algo::Heterogeneous), 5);
  for (int k = 0; k < 100; ++k) t.step();
  const std::string dir = tmpdir("hetero");
  t.save(dir + "/final");
  LoadedModel m = load_model(dir);  // a run directory: its final/ model
  EXPECT_EQ(m.meta.algorithm, Algo::Heterogeneous);
  EXPECT_EQ(m.meta.interactions, 400);
  ASSERT_EQ(m.nets.size(), 2u);
  std::vector<float> x(kObsSize, 0.3f);
  for (int r = 0; r < 2; ++r) {
    // The saved model is the averaged network (train.average_over, on by default).
    torch::NoGradGuard g;
    auto want =
        t.learners()[size_t(r)]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
    auto q = m.nets[size_t(r)]->forward(torch::from_blob(x.data(), {1, kObsSize}));
    for (int a = 0; a < 4; ++a) EXPECT_FLOAT_EQ(want[0][a].item<float>(), q[0][a].item<float>());
  }
}

TEST(Model, BadModelFilesAreRefusedWithTheirPath) {
  Trainer t(small(Algo::Homogeneous), 6);
  const std::string dir = tmpdir("bad");
  t.save(dir);
  auto message = [](const std::string& p) { return input_error_of([&] { load_model(p); }); };
  EXPECT_NE(message(dir + "/nope").find("no such file"), std::string::npos);
  // Truncated weights.
  std::filesystem::resize_file(dir + "/weights.pt", 100);
  EXPECT_NE(message(dir).find("truncated"), std::string::npos) << message(dir);
  // Wrong observation size.
  t.save(dir);
  std::string meta = read_text(dir + "/model.json");
  const auto at = meta.find("\"obs_size\": 18");
  ASSERT_NE(at, std::string::npos);
  meta.replace(at, 14, "\"obs_size\": 20");
  std::ofstream(dir + "/model.json") << meta;
  EXPECT_NE(message(dir).find("obs_size 20"), std::string::npos) << message(dir);
  std::filesystem::remove(dir + "/model.json");
  EXPECT_NE(message(dir).find("no model.json"), std::string::npos);
}

TEST(Model, PythonTorchLoadsTheSavedStateDict) {
  // Debian's python3-torch is the same 1.13.1 as libtorch: a saved model must
  // load with torch.load as a state dict and give the same Q-values, with
  // either head.
  for (const QHead head : {QHead::Plain, QHead::Dueling}) {
    Config c = small(Algo::Homogeneous);
    c.train.head = head;
    Trainer t(c, 7);
    for (int k = 0; k < 100; ++k) t.step();
    const std::string dir = tmpdir(std::string("python_") + name_of(head));
    t.save(dir);
    std::vector<float> x(kObsSize);
    for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.1f * float(k) - 0.7f;
    std::vector<float> q(4);
    {
      torch::NoGradGuard g;  // the saved network is the averaged one
      auto out = t.learners()[0]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
      for (int a = 0; a < 4; ++a) q[size_t(a)] = out[0][a].item<float>();
    }
    std::ofstream ref(dir + "/ref.txt");
    ref.precision(9);
    for (float v : x) ref << v << " ";
    ref << "\n";
    for (float v : q) ref << v << " ";
    ref << "\n";
    ref.close();
    // Debian's interpreter, where python3-torch is installed (not whatever python3 is on PATH).
    const std::string cmd =
        "/usr/bin/python3 " + std::string(RODCARRY_SOURCE_DIR) + "/tests/load_model.py " + dir;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
}

TEST(Model, ANarrowerNetworkSavesItsWidthAndLoadsWithTheSameQValues) {
  Config c = small(Algo::Homogeneous);
  c.train.hidden = 96;
  Trainer t(c, 8);
  for (int k = 0; k < 100; ++k) t.step();
  EXPECT_EQ(t.learners()[0]->online()->fc2->weight.size(0), 96);
  const std::string dir = tmpdir("narrow");
  t.save(dir);
  const std::string meta = read_text(dir + "/model.json");
  EXPECT_NE(meta.find("\"hidden\": 96"), std::string::npos) << meta;
  LoadedModel m = load_model(dir);
  EXPECT_EQ(m.meta.hidden, 96);
  ASSERT_EQ(m.nets.size(), 1u);
  std::vector<float> x(kObsSize);
  for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.05f * float(k) - 0.4f;
  torch::NoGradGuard g;
  auto want = t.learners()[0]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
  auto got = m.nets[0]->forward(torch::from_blob(x.data(), {1, kObsSize}));
  EXPECT_TRUE(torch::equal(want, got));
  // The key is checked like every other: a width outside 8..4096 is refused by name.
  Config refused;
  const std::string bad = input_error_of([&] { apply_override(refused, "train.hidden=4"); });
  EXPECT_NE(bad.find("train.hidden"), std::string::npos) << bad;
}

TEST(Model, ADuelingModelSavesItsHeadAndLoadsWithTheSameQValues) {
  Config c = small(Algo::Centralized);
  c.train.head = QHead::Dueling;
  Trainer t(c, 8);
  for (int k = 0; k < 100; ++k) t.step();
  const std::string dir = tmpdir("dueling");
  t.save(dir);
  std::string meta = read_text(dir + "/model.json");
  EXPECT_NE(meta.find("\"head\": \"dueling\""), std::string::npos) << meta;
  LoadedModel m = load_model(dir);
  EXPECT_EQ(m.meta.head, QHead::Dueling);
  ASSERT_EQ(m.nets.size(), 1u);
  std::vector<float> x(kObsSize);
  for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.07f * float(k) - 0.5f;
  {
    torch::NoGradGuard g;
    auto want = t.learners()[0]->model()->forward(torch::from_blob(x.data(), {1, kObsSize}));
    auto got = m.nets[0]->forward(torch::from_blob(x.data(), {1, kObsSize}));
    ASSERT_EQ(got.size(1), 16);
    EXPECT_TRUE(torch::equal(want, got));
  }
  // Read as a plain network, its weights do not fit: refused by name.
  const auto at = meta.find("\"head\": \"dueling\",\n  ");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir + "/model.json") << meta.substr(0, at) + meta.substr(at + 21);
  const std::string lost = input_error_of([&] { load_model(dir); });
  EXPECT_NE(lost.find("weights.pt lacks 'out.weight'"), std::string::npos) << lost;
  std::string bad = meta;
  bad.replace(bad.find("\"dueling\""), 9, "\"duel\"");
  std::ofstream(dir + "/model.json") << bad;
  const std::string unknown = input_error_of([&] { load_model(dir); });
  EXPECT_NE(unknown.find("unknown head 'duel' (expected plain or dueling)"), std::string::npos)
      << unknown;
}

TEST(Model, AnEnsembleKeepsItsMembersAndActsOnTheirMeanQ) {
  // Two heterogeneous models from different seeds: four networks.
  Trainer t1(small(Algo::Heterogeneous), 11), t2(small(Algo::Heterogeneous), 12);
  for (int k = 0; k < 100; ++k) {
    t1.step();
    t2.step();
  }
  const std::string dir = tmpdir("ensemble");
  t1.save(dir + "/one");
  EXPECT_EQ(read_text(dir + "/one/model.json").find("networks"),
            std::string::npos);  // a single model: as before
  std::vector<LoadedModel> parts;
  parts.push_back(t1.model_copy());
  parts.push_back(t2.model_copy());
  LoadedModel e = ensemble_of(std::move(parts), {"a", "b"});
  ASSERT_EQ(e.meta.members, 2);
  save_model(dir + "/ens", e.meta, e.nets);
  EXPECT_NE(read_text(dir + "/ens/model.json").find("\"networks\": 2"), std::string::npos);
  LoadedModel back = load_model(dir + "/ens");
  ASSERT_EQ(back.meta.members, 2);
  ASSERT_EQ(back.nets.size(), 4u);
  std::vector<float> x(kObsSize);
  for (int k = 0; k < kObsSize; ++k) x[size_t(k)] = 0.05f * float(k) - 0.4f;
  // Member by member, robot by robot: the networks come back in their order.
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(q_of(back.nets[size_t(r)], x), q_of(t1.learners()[size_t(r)]->model(), x));
    EXPECT_EQ(q_of(back.nets[size_t(2 + r)], x), q_of(t2.learners()[size_t(r)]->model(), x));
  }
  // The policy's Q is the members' mean, and it acts greedily on it.
  ModelPolicy p1(t1.model_copy(), Config().task), p2(t2.model_copy(), Config().task),
      pe(std::move(back), Config().task);
  std::vector<float> obs(2 * kObsSize);
  for (size_t k = 0; k < obs.size(); ++k) obs[k] = 0.03f * float(k % 23) - 0.3f;
  const auto a = p1.action_values(obs.data()), b = p2.action_values(obs.data()),
             m = pe.action_values(obs.data());
  ASSERT_EQ(m.size(), 8u);
  bool differ = false;
  for (size_t i = 0; i < m.size(); ++i) {
    EXPECT_NEAR(m[i], 0.5f * (a[i] + b[i]), 1e-4f * (1 + std::abs(m[i])));
    differ = differ || std::abs(a[i] - b[i]) > 1e-3f;
  }
  EXPECT_TRUE(differ);  // two seeds: a mean that is neither member
  Decision d;
  pe.act(obs.data(), 1, nullptr, &d);
  for (int r = 0; r < 2; ++r) {
    const auto* row = m.data() + 4 * r;
    EXPECT_EQ(d.actions[size_t(r)], int(std::max_element(row, row + 4) - row));
  }
}

TEST(Model, AnEnsembleOfUnlikeModelsIsRefusedNamingTheField) {
  Trainer h(small(Algo::Homogeneous), 1), c(small(Algo::Centralized), 1);
  std::vector<LoadedModel> parts;
  parts.push_back(h.model_copy());
  parts.push_back(c.model_copy());
  const std::string algorithm = input_error_of([&] {
    ensemble_of(std::move(parts), {"runs/h", "runs/c"});
  });
  EXPECT_NE(
      algorithm.find("model runs/c: its algorithm centralized differs from runs/h's homogeneous"),
      std::string::npos)
      << algorithm;
  Config dc = small(Algo::Homogeneous);
  dc.train.head = QHead::Dueling;
  Trainer d(dc, 1);
  parts.clear();
  parts.push_back(h.model_copy());
  parts.push_back(d.model_copy());
  const std::string head = input_error_of([&] {
    ensemble_of(std::move(parts), {"runs/h", "runs/d"});
  });
  EXPECT_NE(head.find("model runs/d: its head dueling differs from runs/h's plain"),
            std::string::npos)
      << head;
  // A model file declaring more members than it holds, or too many.
  const std::string dir = tmpdir("members");
  h.save(dir);
  std::string meta = read_text(dir + "/model.json");
  meta.replace(meta.find("\"version\""), 0, "\"members\": 2,\n  ");
  std::ofstream(dir + "/model.json") << meta;
  const std::string lacks = input_error_of([&] { load_model(dir); });
  EXPECT_NE(lacks.find("weights.pt lacks 'member1."), std::string::npos) << lacks;
  // Anything but an integer in [1, 16] is refused by name, not rounded or wrapped.
  for (const std::string bad : {"17", "0", "2.5", "\"two\"", "true", "4294967298", "1e20"}) {
    std::string m = meta;
    m.replace(m.find("\"members\": 2"), 12, "\"members\": " + bad);
    std::ofstream(dir + "/model.json") << m;
    try {
      load_model(dir);
      ADD_FAILURE() << bad << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("model.json \"members\" is "), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(": expected an integer in [1, 16]"), std::string::npos)
          << e.what();
    }
  }
}

namespace {
ModelMeta small_meta(int members) {
  ModelMeta m;
  m.algorithm = Algo::Homogeneous;
  m.actions = network_actions(m.algorithm);
  m.hidden = 8;
  m.members = members;
  return m;
}

std::string saved_model(const std::string& name, int members) {
  torch::manual_seed(3);
  const ModelMeta meta = small_meta(members);
  std::vector<QNetwork> nets;
  for (int i = 0; i < members; ++i) nets.push_back(network_for(meta));
  const std::string dir = scratch::path(name);
  save_model(dir, meta, nets);
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// The message load_model refuses `dir` with ("" when it loads).
std::string refusal(const std::string& dir) {
  try {
    load_model(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Rewrites weights.pt record by record with LibTorch's own writer (so every
// CRC-32 is right), each record's bytes passed through `edit` first.
void rewrite_records(const std::string& dir,
                     const std::function<void(const std::string&, std::string&)>& edit) {
  const std::string file = dir + "/weights.pt";
  std::string out;
  {
    caffe2::serialize::PyTorchStreamReader reader(file);
    caffe2::serialize::PyTorchStreamWriter writer([&out](const void* p, size_t n) {
      out.append(static_cast<const char*>(p), n);
      return n;
    });
    for (const std::string& name : reader.getAllRecords()) {
      if (name == "version") continue;  // the writer writes its own
      auto [data, size] = reader.getRecord(name);
      std::string bytes(static_cast<const char*>(data.get()), size);
      edit(name, bytes);
      writer.writeRecord(name, bytes.data(), bytes.size());
    }
    writer.writeEndOfFile();
  }
  spit(file, out);
}

// Every record as it was except `cut`, of which only the first half is kept:
// a valid zip (its CRCs right) whose tensor record is shorter than the
// tensor's shape.
void cut_record(const std::string& dir, const std::string& cut) {
  rewrite_records(dir, [&](const std::string& name, std::string& bytes) {
    if (name == cut) bytes.resize(bytes.size() / 2);
  });
}
}  // namespace

TEST(ModelFile, ASavedModelLoads) {
  const std::string dir = saved_model("good", 2);
  const LoadedModel m = load_model(dir);
  EXPECT_EQ(m.meta.members, 2);
  EXPECT_EQ(m.nets.size(), 2u);
}

TEST(ModelFile, ATensorRecordShorterThanItsShapeIsRefused) {
  const std::string dir = saved_model("cut", 1);
  // data/0 is the first tensor saved (the first layer's weight, 8 × 18 floats).
  cut_record(dir, "data/0");
  const std::string m = refusal(dir);
  EXPECT_NE(m.find("fewer bytes than its shape needs"), std::string::npos) << m;
}

TEST(ModelFile, AFlippedByteInTheTensorDataIsRefused) {
  const std::string dir = saved_model("flip", 1);
  const std::string file = dir + "/weights.pt";
  size_t at = 0;
  {
    caffe2::serialize::PyTorchStreamReader reader(file);
    at = reader.getRecordOffset("data/0");
  }
  std::string bytes = slurp(file);
  ASSERT_LT(at + 20, bytes.size());
  bytes[at + 17] = char(bytes[at + 17] ^ 0x10);  // a weight's exponent bit: still a finite float
  spit(file, bytes);
  const std::string m = refusal(dir);
  EXPECT_NE(m.find("record archive/data/0 fails its CRC-32 check"), std::string::npos) << m;
}

TEST(ModelFile, ACutFileIsRefusedAsDamaged) {
  const std::string dir = saved_model("short", 1);
  const std::string file = dir + "/weights.pt";
  const std::string bytes = slurp(file);
  spit(file, bytes.substr(0, bytes.size() - 30));
  const std::string m = refusal(dir);
  EXPECT_NE(m.find("weights.pt is"), std::string::npos) << m;
}

// Found by fuzzing (tests/fuzz/corpus/weights/end_record_too_far_back.pt):
// LibTorch's zip reader searches for the end record backwards in 4 KB steps
// and, when it lies further back than the step that starts in the file's
// first 4093 bytes, reads before the file's buffer (ASan: heap over-read).
TEST(ModelFile, AZipEndRecordFarFromTheFileEndIsRefusedBeforeLibTorchReadsIt) {
  for (size_t tail : {4097u, 6000u, 9000u}) {
    const std::string dir = saved_model("far_end_" + std::to_string(tail), 1);
    std::string bytes = "0123456789";
    bytes += std::string("PK\x05\x06", 4) + std::string(18, '\0');  // an empty directory
    bytes += std::string(tail - 22, 'x');
    spit(dir + "/weights.pt", bytes);
    const std::string m = refusal(dir);
    EXPECT_NE(m.find("weights.pt is truncated or damaged"), std::string::npos) << tail << ": " << m;
  }
}

// Found by fuzzing: a data.pkl whose string declares a length past its end
// (there, a tensor's record put in the pickle's place, its CRC-32 right) had
// LibTorch's unpickler allocate 2.8 GB first. The loader walks the pickle
// before LibTorch does; the records are written again by LibTorch's own
// writer, so every CRC-32 is right.
TEST(ModelFile, APickleWhoseStringRunsPastItsEndIsRefusedBeforeLibTorchReadsIt) {
  for (int variant = 0; variant < 3; ++variant) {
    const std::string dir = saved_model("pickle_" + std::to_string(variant), 1);
    rewrite_records(dir, [&](const std::string& name, std::string& bytes) {
      if (name != "data.pkl") return;
      if (variant == 0) {  // the first string's length: 2.8 GB
        const size_t x = bytes.find('X');
        ASSERT_NE(x, std::string::npos);
        bytes.replace(x + 1, 4, std::string("\x4c\x5e\xbe\xa7", 4));
      } else if (variant == 1) {  // an opcode a tensor dictionary does not use
        bytes.insert(2, 1, char(0x92));
      } else {  // no STOP
        bytes.pop_back();
      }
    });
    const std::string m = refusal(dir);
    EXPECT_NE(m.find("data.pkl is not a tensor dictionary"), std::string::npos)
        << variant << ": " << m;
  }
}

TEST(ModelFile, NaNOrInfiniteWeightsAreRefusedByName) {
  for (double bad : {std::nan(""), HUGE_VAL}) {
    torch::manual_seed(3);
    const ModelMeta meta = small_meta(1);
    std::vector<QNetwork> nets{network_for(meta)};
    {
      torch::NoGradGuard g;
      nets[0]->named_parameters()[1].value().view(-1)[3] = bad;
    }
    const std::string name = nets[0]->named_parameters()[1].key();
    const std::string dir = scratch::path(std::isnan(bad) ? "nan" : "inf");
    save_model(dir, meta, nets);
    const std::string m = refusal(dir);
    EXPECT_NE(m.find("'" + name + "' holds NaN or infinite weights"), std::string::npos) << m;
  }
}

TEST(ModelFile, TheTensorsMustMatchTheDeclaredMembersExactly) {
  const std::string dir = saved_model("members", 2);
  std::string json = slurp(dir + "/model.json");
  const size_t at = json.find("\"networks\": 2");
  ASSERT_NE(at, std::string::npos) << json;
  json.replace(at, 13, "\"networks\": 1");
  spit(dir + "/model.json", json);
  const std::string m = refusal(dir);
  EXPECT_NE(m.find("weights.pt holds 'member1."), std::string::npos) << m;
  EXPECT_NE(m.find("\"networks\""), std::string::npos) << m;
}

// Found by fuzzing (the class fuzz_run_json and fuzz_trainer_state found:
// nlohmann converts a float to an integer, undefined past its range): an
// integer field of model.json written as a float (obs_size 18.0, actions
// 1e30) is refused naming the field; the file as written still loads.
TEST(ModelJson, AnIntegerFieldWrittenAsAFloatIsRefused) {
  const std::string dir = scratch::path("model");
  ModelMeta meta;
  meta.hidden = 8;
  meta.interactions = 1000;
  std::vector<QNetwork> nets = {network_for(meta)};
  save_model(dir, meta, nets);
  std::ifstream in(dir + "/model.json");
  const nlohmann::json good = nlohmann::json::parse(in);
  EXPECT_EQ(load_model(dir).meta.hidden, 8);
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, double>>{{"obs_size", 18.0},
                                                   {"actions", 1e30},
                                                   {"interactions", 1e30},
                                                   {"episodes", -1e300},
                                                   {"version", 1.0}}) {
    nlohmann::json j = good;
    j[key] = value;
    std::ofstream(dir + "/model.json") << j.dump();
    try {
      load_model(dir);
      ADD_FAILURE() << key << " " << value << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("\"" + key + "\""), std::string::npos) << e.what();
    }
  }
}
