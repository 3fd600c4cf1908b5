// Model files (core/learn/model_file.h): a damaged or inconsistent weights.pt
// is refused with a message naming what is wrong, never loaded as something else.
#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "core/learn/model_file.h"
#include "core/sim/error.h"
#include "tests/scratch.h"

using namespace rodcarry;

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

// Rewrites weights.pt with every record as it was except `cut`, of which only
// the first half is kept: a valid zip (its CRCs right) whose tensor record is
// shorter than the tensor's shape.
void cut_record(const std::string& dir, const std::string& cut) {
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
      writer.writeRecord(name, data.get(), name == cut ? size / 2 : size);
    }
    writer.writeEndOfFile();
  }
  spit(file, out);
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
  const size_t at = json.find("\"members\": 2");
  ASSERT_NE(at, std::string::npos) << json;
  json.replace(at, 12, "\"members\": 1");
  spit(dir + "/model.json", json);
  const std::string m = refusal(dir);
  EXPECT_NE(m.find("weights.pt holds 'member1."), std::string::npos) << m;
  EXPECT_NE(m.find("\"members\""), std::string::npos) << m;
}
