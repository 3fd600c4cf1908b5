#include "core/sim/presets.h"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "core/sim/error.h"
#include "core/sim/files.h"
#include "core/sim/parse.h"

namespace rodcarry {

std::vector<Preset> load_presets(const std::string& path, const TaskConfig& task) {
  const std::string text = read_file(
      path, kMaxPresetsBytes, "presets");  // InputError: missing, a directory, a device, a loop
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "presets " << path << ": " << e.description() << " (line " << e.source().begin.line
       << ")";
    throw InputError(os.str());
  }
  for (auto&& [k, v] : root)
    if (k.str() != "case")
      throw InputError("presets " + path + ": unknown top-level key '" + std::string(k.str()) +
                       "' (expected [[case]] entries)");
  const toml::array* cases = root["case"].as_array();
  if (!cases || cases->empty()) throw InputError("presets " + path + ": no [[case]] entries");
  std::vector<Preset> out;
  int index = 0;
  for (const toml::node& node : *cases) {
    ++index;
    std::string where = "presets " + path + ": entry " + std::to_string(index);
    const toml::table* t = node.as_table();
    if (!t) throw InputError(where + " is not a table");
    Preset p;
    p.name = t->get("name") && t->get("name")->is_string() ? *t->get("name")->value<std::string>()
                                                           : "case " + std::to_string(index);
    where += " ('" + p.name + "')";
    for (auto&& [k, v] : *t) {
      std::string key(k.str());
      if (key != "name" && key != "x" && key != "y" && key != "phi" && key != "theta1" &&
          key != "theta2")
        throw InputError(where + ": unknown key '" + key +
                         "' (accepted: name, x, y, phi, theta1, theta2)");
    }
    auto number = [&](const char* key, bool required, double fallback) {
      const toml::node* n = t->get(key);
      if (!n) {
        if (required) throw InputError(where + ": missing '" + key + "' (a number, m or rad)");
        return fallback;
      }
      auto v = n->value<double>();
      if (!v || !std::isfinite(*v))
        throw InputError(where + ": '" + key + "' must be a finite number");
      return *v;
    };
    const double x = number("x", true, 0), y = number("y", true, 0), phi = number("phi", true, 0);
    p.start = perpendicular_start(x, y, phi);
    const bool has1 = t->contains("theta1"), has2 = t->contains("theta2");
    if (has1 != has2) throw InputError(where + ": give both theta1 and theta2, or neither");
    p.start.theta1 = wrap_angle(number("theta1", false, p.start.theta1));
    p.start.theta2 = wrap_angle(number("theta2", false, p.start.theta2));
    if (auto problem = check_start(task, p.start))
      throw InputError(where + ": " + problem->message);
    out.push_back(p);
  }
  return out;
}

size_t save_presets(const std::string& path, const std::vector<Preset>& presets) {
  std::string text = "# rodcarry presets: named initial conditions (m, rad)\n";
  size_t written = 0;
  for (const auto& p : presets) {
    std::ostringstream os;
    os.precision(17);
    toml::table t{{"name", p.name}};
    os << "\n[[case]]\nname = " << t["name"] << "\nx = " << p.start.x << "\ny = " << p.start.y
       << "\nphi = " << p.start.phi << "\ntheta1 = " << p.start.theta1
       << "\ntheta2 = " << p.start.theta2 << "\n";
    const std::string entry = os.str();
    if (int64_t(text.size() + entry.size()) > kMaxPresetsBytes) break;
    text += entry;
    ++written;
  }
  write_file_atomically(path, text);
  return written;
}

std::string printable_name(const std::string& name) {
  std::string out;
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    char buf[12];
    if (c < 0x20 || c == 0x7f) {
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else if (c == 0xC2 && i + 1 < name.size() &&
               static_cast<unsigned char>(name[i + 1]) >= 0x80 &&
               static_cast<unsigned char>(name[i + 1]) <= 0x9F) {
      // U+0080..U+009F, the C1 controls (CSI among them).
      std::snprintf(buf, sizeof buf, "\\u{%02x}", static_cast<unsigned char>(name[i + 1]));
      out += buf;
      ++i;
    } else {
      out += char(c);
    }
  }
  return out;
}

InitialCondition parse_pose(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  auto refuse = [&](const std::string& field, bool angle, const char* what) {
    throw InputError("--pose " + text + ": '" + field + "' " + what +
                     " (expected x,y,phi or x,y,phi,th1,th2; " +
                     (angle ? "angles in radians, or degrees as 90deg)" : "x and y in metres)"));
  };
  while (std::getline(ss, item, ',')) {
    // The angles (phi, th1, th2) are in radians, or in degrees with a "deg"
    // suffix ("90deg"), as the app's fields show them; x and y are metres.
    const bool angle = v.size() >= 2;
    std::string_view number = item;
    if (number.size() > 1 && number[0] == '+' && number[1] != '-' && number[1] != '+')
      number.remove_prefix(1);  // "+90deg"
    const std::string_view deg = "deg";
    const bool in_degrees =
        angle && number.size() > deg.size() && number.substr(number.size() - deg.size()) == deg;
    if (in_degrees) number.remove_suffix(deg.size());
    const auto d = parse_double(number);
    if (!d) refuse(item, angle, "is not a number");
    const double value = in_degrees ? *d * kPi / 180 : *d;
    if (!std::isfinite(value)) refuse(item, angle, "is out of range");
    v.push_back(value);
  }
  if (!text.empty() && text.back() == ',')
    refuse("", v.size() >= 2, "(after the last comma) is not a number");
  if (v.size() != 3 && v.size() != 5)
    throw InputError("--pose " + text +
                     ": expected 3 or 5 comma-separated numbers (x,y,phi[,th1,th2])");
  InitialCondition ic = perpendicular_start(v[0], v[1], v[2]);
  if (v.size() == 5) {
    ic.theta1 = wrap_angle(v[3]);
    ic.theta2 = wrap_angle(v[4]);
  }
  return ic;
}

}  // namespace rodcarry
