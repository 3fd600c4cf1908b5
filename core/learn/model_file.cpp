#include "core/learn/model_file.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/run_dir.h"

namespace rodcarry {

namespace fs = std::filesystem;

namespace {
// weights.pt of the largest accepted model (hidden 4096, 16 actions) is about
// 70 MB; anything far bigger is not a model.
constexpr int64_t kMaxWeightsBytes = int64_t(256) << 20;
constexpr int64_t kMaxMetaBytes = 1 << 20;

// Weight-name prefix of network i of the member-by-member list.
std::string prefix(const ModelMeta& m, size_t i) {
  const size_t per = size_t(network_count(m.algorithm)), member = i / per;
  return (member > 0 ? "member" + std::to_string(member) + "." : std::string()) +
         (per == 2 ? "robot" + std::to_string(i % per + 1) + "." : "");
}

// An integer field of model.json in [lo, hi] (absent: `fallback`); anything
// else (a fraction, a string, a boolean, out of range) is refused by name.
int int_field(const nlohmann::json& j, const char* key, int fallback, int lo, int hi,
              const std::string& where) {
  if (!j.contains(key)) return fallback;
  const auto& v = j[key];
  bool ok = false;
  if (v.is_number_unsigned())
    ok = v.get<uint64_t>() <= uint64_t(hi) && int64_t(v.get<uint64_t>()) >= lo;
  else if (v.is_number_integer())
    ok = v.get<int64_t>() >= lo && v.get<int64_t>() <= hi;
  if (!ok)
    throw InputError(where + "model.json \"" + key + "\" is " + v.dump() +
                     ": expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "]");
  return int(v.get<int64_t>());
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// CRC-32 (the zip format's: reflected polynomial 0xEDB88320), table-driven.
uint32_t crc32_of(const unsigned char* data, size_t n) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Little-endian fields of the zip structures; reads past the end are refused
// by the caller's bounds checks before they are made.
uint64_t le(const std::string& b, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + size_t(i)]);
  return v;
}

// weights.pt is a zip archive (torch::pickle_save) whose records LibTorch
// reads without checking their CRC-32. Walks the central directory and checks
// that every record lies inside the file, is stored uncompressed, and has
// the CRC-32 the directory records, so a flipped or cut byte is refused
// rather than loaded as a different weight.
// The pickle of weights.pt (a data.pkl record), walked opcode by opcode
// before LibTorch's unpickler sees it: only the opcodes a tensor dictionary
// is written with (torch::pickle_save, protocol 2, and their near kin), each
// argument inside the record, a STOP at its end. LibTorch's unpickler takes
// a string's declared length on trust and allocates it first: a data.pkl
// record swapped for a tensor's (its CRC-32 right) asked for 2.8 GB (found by
// fuzzing).
void check_pickle(const std::string& b, size_t at, size_t size, const std::string& record) {
  const size_t end = at + size;
  auto refuse = [&](const char* why) { throw InputError(record + why); };
  auto need = [&](size_t n) {
    if (end - at < n) refuse("is not a tensor dictionary (its pickle runs past its end)");
  };
  auto line = [&] {  // a newline-terminated argument
    const size_t nl = b.find('\n', at);
    if (nl == std::string::npos || nl >= end)
      refuse("is not a tensor dictionary (its pickle runs past its end)");
    at = nl + 1;
  };
  while (at < end) {
    const unsigned char op = static_cast<unsigned char>(b[at++]);
    switch (op) {
      case '.':  // STOP
        return;
      case '(':
      case '}':
      case ')':
      case ']':
      case 't':
      case 'N':
      case 'R':
      case 's':
      case 'u':
      case 'a':
      case 'e':
      case 'b':
      case 'Q':
      case 0x85:
      case 0x86:
      case 0x87:
      case 0x88:
      case 0x89:
      case 0x94:
        break;  // MARK, empty containers, tuples, NONE, REDUCE, SETITEM(S), APPEND(S), BUILD,
                // BINPERSID, TUPLE1-3, NEWTRUE, NEWFALSE, MEMOIZE: no argument
      case 0x80:
      case 'q':
      case 'h':
      case 'K':  // PROTO, BINPUT, BINGET, BININT1
        need(1), at += 1;
        break;
      case 'M':  // BININT2
        need(2), at += 2;
        break;
      case 'r':
      case 'j':
      case 'J':  // LONG_BINPUT, LONG_BINGET, BININT
        need(4), at += 4;
        break;
      case 'G':
      case 0x95:  // BINFLOAT, FRAME
        need(8), at += 8;
        break;
      case 'c':  // GLOBAL: module and name, a line each
        line(), line();
        break;
      case 'X': {  // BINUNICODE: a 4-byte length, then the string
        need(4);
        const size_t n = size_t(le(b, at, 4));
        at += 4;
        need(n), at += n;
        break;
      }
      case 0x8c:
      case 0x8a: {  // SHORT_BINUNICODE, LONG1: a 1-byte length
        need(1);
        const size_t n = static_cast<unsigned char>(b[at++]);
        need(n), at += n;
        break;
      }
      default:
        refuse(
            "is not a tensor dictionary (its pickle holds an opcode a tensor dictionary does "
            "not use)");
    }
  }
  refuse("is not a tensor dictionary (its pickle has no end)");
}

// The end-of-central-directory record, found as LibTorch's zip reader
// (miniz) finds it: its signature searched backwards in 4096-byte chunks that
// overlap by 3 bytes, the last one with 22 bytes after it. When the record is
// not in a chunk that begins past the file's first 4093 bytes, miniz steps
// to a negative offset and reads before the file's buffer (a heap over-read
// found by fuzzing): such a file is refused before LibTorch sees it.
size_t find_end_record(const std::string& b, const std::string& damaged) {
  const int64_t n = int64_t(b.size());
  int64_t chunk = std::max<int64_t>(n - 4096, 0);
  for (;;) {
    const int64_t len = std::min<int64_t>(4096, n - chunk);
    for (int64_t i = len - 4; i >= 0; --i)
      if (le(b, size_t(chunk + i), 4) == 0x06054b50 && n - (chunk + i) >= 22)
        return size_t(chunk + i);
    if (chunk == 0 || n - chunk >= 65535 + 22)
      throw InputError(damaged + "no zip central directory");
    if (chunk < 4093)
      throw InputError(damaged +
                       "its zip central directory's end record is too far from the file's end");
    chunk -= 4093;
  }
}

std::vector<uint64_t> check_zip(const std::string& b, const std::string& where) {
  std::vector<uint64_t> storage_sizes;  // of the tensor records, ".../data/<key>"
  const std::string damaged = where + "weights.pt is truncated or damaged: ";
  const size_t n = b.size();
  if (n < 22) throw InputError(damaged + "too short to be a zip archive");
  const size_t eocd = find_end_record(b, damaged);
  uint64_t entries = le(b, eocd + 10, 2), cd_size = le(b, eocd + 12, 4),
           cd_offset = le(b, eocd + 16, 4);
  // Zip64, as miniz reads it: whenever a zip64 locator sits just before the
  // record and points at a zip64 record, that record's counts are the ones
  // used, whatever the plain record says (LibTorch's writer always writes
  // both; a plain record that says "no entries" beside a zip64 one that
  // lists them was found by fuzzing).
  bool zip64 = false;
  if (eocd >= 20 + 56 && le(b, eocd - 20, 4) == 0x07064b50) {
    const uint64_t z = le(b, eocd - 20 + 8, 8);
    if (z > n - 56) throw InputError(damaged + "its zip64 directory record is missing");
    if (le(b, size_t(z), 4) == 0x06064b50) {
      zip64 = true;
      entries = le(b, size_t(z) + 32, 8);
      cd_size = le(b, size_t(z) + 40, 8);
      cd_offset = le(b, size_t(z) + 48, 8);
    }
  }
  if (!zip64 && (entries == 0xFFFF || cd_size == 0xFFFFFFFF || cd_offset == 0xFFFFFFFF))
    throw InputError(damaged + "its zip64 directory record is missing");
  if (cd_offset > n || cd_size > n - cd_offset || entries > cd_size / 46)
    throw InputError(damaged + "its zip central directory lies outside the file");
  size_t at = size_t(cd_offset);
  const size_t cd_end = size_t(cd_offset + cd_size);
  for (uint64_t e = 0; e < entries; ++e) {
    if (cd_end - at < 46 || le(b, at, 4) != 0x02014b50)
      throw InputError(damaged + "its zip central directory is cut or malformed");
    const uint64_t method = le(b, at + 10, 2), crc = le(b, at + 16, 4);
    uint64_t csize = le(b, at + 20, 4), usize = le(b, at + 24, 4), offset = le(b, at + 42, 4);
    const size_t name_len = size_t(le(b, at + 28, 2)), extra_len = size_t(le(b, at + 30, 2)),
                 comment_len = size_t(le(b, at + 32, 2));
    if (cd_end - at - 46 < name_len + extra_len + comment_len)
      throw InputError(damaged + "its zip central directory is cut or malformed");
    const std::string name = b.substr(at + 46, name_len);
    // Zip64 sizes and offset, in that order, for the fields that are 0xFFFFFFFF.
    for (size_t x = at + 46 + name_len, x_end = x + extra_len; x + 4 <= x_end;) {
      const uint64_t id = le(b, x, 2), len = le(b, x + 2, 2);
      if (len > x_end - x - 4) break;
      if (id == 0x0001) {
        size_t f = x + 4;
        auto take = [&](uint64_t& field) {
          if (field == 0xFFFFFFFF && f + 8 <= x + 4 + len) field = le(b, f, 8), f += 8;
        };
        take(usize);
        take(csize);
        take(offset);
      }
      x += 4 + size_t(len);
    }
    const std::string record = damaged + "record " + name + " ";
    if (method != 0 || csize != usize)
      throw InputError(record + "is compressed (LibTorch stores records as they are)");
    if (offset > n || n - offset < 30 || le(b, size_t(offset), 4) != 0x04034b50)
      throw InputError(record + "has no local header");
    const uint64_t data =
        offset + 30 + le(b, size_t(offset) + 26, 2) + le(b, size_t(offset) + 28, 2);
    if (data > n || usize > n - data) throw InputError(record + "runs past the end of the file");
    if (crc32_of(reinterpret_cast<const unsigned char*>(b.data()) + data, size_t(usize)) != crc)
      throw InputError(record + "fails its CRC-32 check");
    const size_t slash = name.rfind('/');
    if (slash != std::string::npos && slash >= 5 && name.compare(slash - 5, 6, "/data/") == 0)
      storage_sizes.push_back(usize);
    if (name == "data.pkl" ||
        (slash != std::string::npos && name.compare(slash, 9, "/data.pkl") == 0 &&
         name.size() == slash + 9))
      check_pickle(b, size_t(data), size_t(usize), record);
    at += 46 + name_len + extra_len + comment_len;
  }
  return storage_sizes;
}

// Bytes a tensor's elements reach in its storage, from its sizes and strides.
uint64_t bytes_reached(const at::Tensor& t) {
  if (t.numel() == 0) return 0;
  uint64_t last = uint64_t(t.storage_offset());
  for (int64_t d = 0; d < t.dim(); ++d) last += uint64_t(t.size(d) - 1) * uint64_t(t.stride(d));
  return (last + 1) * uint64_t(t.element_size());
}
}  // namespace

void save_model(const std::string& dir, const ModelMeta& meta, std::vector<QNetwork>& nets) {
  if (meta.members < 1 || nets.size() != size_t(meta.members * network_count(meta.algorithm)))
    throw std::logic_error("save_model: the networks do not match the model's members");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the model directory: " + ec.message());
  c10::Dict<std::string, at::Tensor> dict;
  for (size_t i = 0; i < nets.size(); ++i)
    for (const auto& p : nets[i]->named_parameters())
      dict.insert(prefix(meta, i) + p.key(), p.value().detach().clone());
  const std::vector<char> bytes = torch::pickle_save(dict);
  write_file_atomically((fs::path(dir) / "weights.pt").string(),
                        std::string_view(bytes.data(), bytes.size()));
  nlohmann::ordered_json j;
  j["algorithm"] = name_of(meta.algorithm);
  j["obs_size"] = meta.obs_size;
  j["actions"] = meta.actions;
  j["hidden"] = meta.hidden;
  if (meta.input != InputEncoding::Raw) j["input"] = name_of(meta.input);
  if (meta.head != QHead::Plain) j["head"] = name_of(meta.head);
  j["interactions"] = meta.interactions;
  j["episodes"] = meta.episodes;
  j["shaping"] = meta.shaping;
  j["reward_scale"] = meta.reward_scale;
  // The networks of an ensemble ("members" in files written before: still read).
  if (meta.members > 1) j["networks"] = meta.members;
  if (meta.trainings > 1) j["trainings"] = meta.trainings;
  j["version"] = meta.version;
  write_file_atomically((fs::path(dir) / "model.json").string(), j.dump(2) + "\n");
}

std::string resolve_model_dir(const std::string& path) { return resolve_model_path(path); }

std::string model_fingerprint(const std::string& path) {
  const fs::path dir = resolve_model_dir(path);
  uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bits
  auto mix = [&h](const std::string& bytes) {
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  mix(read_file((dir / "model.json").string(), kMaxMetaBytes, "model.json of"));
  mix(std::string(1, '\0'));  // model.json never holds a NUL: this marks where it ends
  mix(read_file((dir / "weights.pt").string(), kMaxWeightsBytes, "weights.pt of"));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)h);
  return hex;
}

QNetwork network_for(const ModelMeta& meta) {
  return make_network(meta.obs_size, meta.actions, meta.hidden, meta.input, meta.head);
}

LoadedModel load_model(const std::string& path) {
  const fs::path dir = resolve_model_dir(path);
  LoadedModel m;
  const std::string where = "model " + path + ": ";
  std::string algorithm, input, head;
  try {
    const auto j = nlohmann::json::parse(
        read_file((dir / "model.json").string(), kMaxMetaBytes, "model.json of"));
    // nlohmann converts a float to an integer too, undefined past its range (1e30).
    for (const char* key :
         {"obs_size", "actions", "interactions", "episodes", "version", "networks", "trainings"})
      if (j.contains(key) && !j[key].is_number_integer())
        throw InputError(where + "model.json \"" + key + "\" is " + j[key].dump() +
                         ": expected an integer");
    algorithm = j.at("algorithm").get<std::string>();
    m.meta.obs_size = j.at("obs_size").get<int>();
    m.meta.actions = j.at("actions").get<int>();
    if (!j.contains("hidden")) throw InputError(where + "model.json lacks \"hidden\"");
    m.meta.hidden = int_field(j, "hidden", 0, 1, kMaxHidden, where);
    input = j.value("input", std::string("raw"));
    head = j.value("head", std::string("plain"));
    m.meta.interactions = j.at("interactions").get<int64_t>();
    m.meta.episodes = j.value("episodes", int64_t(0));
    m.meta.shaping = j.value("shaping", 0.0);
    m.meta.reward_scale = j.value("reward_scale", 1.0);
    m.meta.members =
        int_field(j, j.contains("networks") ? "networks" : "members", 1, 1, kMaxMembers, where);
    m.meta.trainings = int_field(j, "trainings", 1, 1, kMaxMembers, where);
    m.meta.version = j.at("version").get<int>();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(where + "model.json is malformed (" + std::string(e.what()) + ")");
  }
  const auto algo = parse_name<Algo>(algorithm);
  if (!algo)
    throw InputError(where + "unknown algorithm '" + algorithm + "' (expected " +
                     names_list<Algo>() + ")");
  m.meta.algorithm = *algo;
  const auto enc = parse_name<InputEncoding>(input);
  if (!enc)
    throw InputError(where + "unknown input encoding '" + input + "' (expected " +
                     names_list<InputEncoding>() + ")");
  m.meta.input = *enc;
  const auto q_head = parse_name<QHead>(head);
  if (!q_head)
    throw InputError(where + "unknown head '" + head + "' (expected " + names_list<QHead>() + ")");
  m.meta.head = *q_head;
  if (m.meta.version != kModelVersion)
    throw InputError(where + "model.json version " + std::to_string(m.meta.version) +
                     " is not known (this build reads " + std::to_string(kModelVersion) + ")");
  const int want_actions = network_actions(*algo);
  if (m.meta.obs_size != kObsSize || m.meta.actions != want_actions)
    throw InputError(where + algorithm + " model has obs_size " + std::to_string(m.meta.obs_size) +
                     " and " + std::to_string(m.meta.actions) + " actions; expected " +
                     std::to_string(kObsSize) + " and " + std::to_string(want_actions));
  if (!(m.meta.reward_scale > 0 && m.meta.reward_scale < 1e12) ||
      !(m.meta.shaping >= 0 && m.meta.shaping < 1e12) || m.meta.interactions < 0 ||
      m.meta.episodes < 0)
    throw InputError(
        where + "model.json has a reward_scale, shaping, interactions or episodes out of range");
  const std::string bytes =
      read_file((dir / "weights.pt").string(), kMaxWeightsBytes, "weights.pt of");
  std::vector<uint64_t> record_sizes = check_zip(bytes, where);
  c10::IValue loaded;
  try {
    loaded = torch::pickle_load(std::vector<char>(bytes.begin(), bytes.end()));
  } catch (const std::exception&) {
    throw InputError(where + "weights.pt is truncated or not a tensor dictionary");
  }
  if (!loaded.isGenericDict()) throw InputError(where + "weights.pt is not a tensor dictionary");
  const auto dict = loaded.toGenericDict();
  // LibTorch sizes each storage as the pickle declares, not as its record
  // holds: a record cut short would be read past its end. Each storage is
  // one record of exactly its size, so the two lists of sizes must agree
  // before any weight is read.
  {
    std::vector<uint64_t> storage_sizes;
    std::vector<std::pair<uint64_t, std::string>> named;
    std::set<const void*> seen;
    for (const auto& kv : dict) {
      if (!kv.value().isTensor()) continue;
      const at::Tensor t = kv.value().toTensor();
      if (!t.has_storage() || !seen.insert(t.storage().unsafeGetStorageImpl()).second) continue;
      storage_sizes.push_back(uint64_t(t.storage().nbytes()));
      named.push_back({storage_sizes.back(), kv.key().isString() ? kv.key().toStringRef() : "?"});
    }
    std::sort(storage_sizes.begin(), storage_sizes.end());
    std::sort(record_sizes.begin(), record_sizes.end());
    if (storage_sizes != record_sizes) {
      std::string which = "a tensor";
      for (const auto& [size, key] : named)
        if (!std::binary_search(record_sizes.begin(), record_sizes.end(), size)) {
          which = "'" + key + "'";
          break;
        }
      throw InputError(where + "weights.pt is damaged: " + which +
                       " holds fewer bytes than its shape needs (its record is cut short)");
    }
  }
  size_t expected = 0;  // names the declared members have
  for (int i = 0; i < network_count(*algo) * m.meta.members; ++i) {
    QNetwork net = network_for(m.meta);
    torch::NoGradGuard g;
    for (auto& p : net->named_parameters()) {
      const std::string key = prefix(m.meta, size_t(i)) + p.key();
      auto it = dict.find(key);
      if (it == dict.end()) throw InputError(where + "weights.pt lacks '" + key + "'");
      if (!it->value().isTensor()) throw InputError(where + "'" + key + "' is not a tensor");
      const at::Tensor t = it->value().toTensor();
      if (t.sizes() != p.value().sizes() || t.scalar_type() != p.value().scalar_type())
        throw InputError(where + "'" + key + "' has the wrong shape or type");
      // A record shorter than its shape (a damaged file) would be read past its end.
      if (!t.has_storage() || bytes_reached(t) > uint64_t(t.storage().nbytes()))
        throw InputError(where + "weights.pt is damaged: '" + key + "' holds fewer bytes than " +
                         "its shape needs");
      if (!torch::isfinite(t).all().item<bool>())
        throw InputError(where + "'" + key + "' holds NaN or infinite weights");
      p.value().copy_(t);
      ++expected;
    }
    net->eval();
    m.nets.push_back(net);
  }
  // Every tensor belongs to a declared member: "members": 1 over a
  // two-member file is refused, not read as its first member.
  if (dict.size() != expected) {
    std::string extra;
    for (const auto& kv : dict) {
      const std::string k = kv.key().isString() ? kv.key().toStringRef() : "?";
      bool known = false;
      for (int i = 0; i < network_count(*algo) * m.meta.members && !known; ++i)
        for (const auto& p : m.nets[size_t(i)]->named_parameters())
          if (prefix(m.meta, size_t(i)) + p.key() == k) known = true;
      if (!known) {
        extra = k;
        break;
      }
    }
    throw InputError(where + "weights.pt holds '" + extra + "', which a model of " +
                     std::to_string(m.meta.members) + " network" + (m.meta.members > 1 ? "s" : "") +
                     " does not have (model.json \"networks\" and the weights disagree)");
  }
  return m;
}

LoadedModel copy_model(const LoadedModel& m) {
  LoadedModel copy;
  copy.meta = m.meta;
  torch::NoGradGuard g;
  for (const auto& net : m.nets) {
    QNetwork n = network_for(copy.meta);
    auto src = net->parameters(), dst = n->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
    n->eval();
    copy.nets.push_back(n);
  }
  return copy;
}

LoadedModel ensemble_of(std::vector<LoadedModel> models, const std::vector<std::string>& names) {
  if (models.empty()) throw std::logic_error("ensemble_of: no models");
  LoadedModel out;
  out.meta = models[0].meta;
  out.meta.members = 0;
  out.meta.trainings = 0;
  const ModelMeta& a = models[0].meta;
  for (size_t i = 0; i < models.size(); ++i) {
    const ModelMeta& b = models[i].meta;
    std::string differs, mine, theirs;
    if (b.algorithm != a.algorithm)
      differs = "algorithm", mine = name_of(b.algorithm), theirs = name_of(a.algorithm);
    else if (b.hidden != a.hidden)
      differs = "hidden width", mine = std::to_string(b.hidden), theirs = std::to_string(a.hidden);
    else if (b.input != a.input)
      differs = "input encoding", mine = name_of(b.input), theirs = name_of(a.input);
    else if (b.head != a.head)
      differs = "head", mine = name_of(b.head), theirs = name_of(a.head);
    else if (b.shaping != a.shaping)
      differs = "shaping", mine = number_text(b.shaping), theirs = number_text(a.shaping);
    else if (b.reward_scale != a.reward_scale)
      differs = "reward scale", mine = number_text(b.reward_scale),
      theirs = number_text(a.reward_scale);
    if (!differs.empty())
      throw InputError("model " + names[i] + ": its " + differs + " " + mine + " differs from " +
                       names[0] + "'s " + theirs +
                       " (an ensemble's models must share algorithm, sizes, input, head, shaping "
                       "and reward scale)");
    out.meta.members += b.members;
    out.meta.trainings += b.trainings;
    for (auto& n : models[i].nets) out.nets.push_back(std::move(n));
  }
  if (out.meta.members > kMaxMembers)
    throw InputError("an ensemble of " + std::to_string(out.meta.members) +
                     " networks is too large: at most " + std::to_string(kMaxMembers));
  return out;
}

}  // namespace rodcarry
