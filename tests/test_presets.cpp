#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/sim/error.h"
#include "core/sim/presets.h"
#include "tests/scratch.h"

using namespace rodcarry;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const std::string p = scratch::path(name);
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const std::string& path) {
  try {
    load_presets(path, TaskConfig{});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Presets, ShippedCasesLoadAndAreValid) {
  TaskConfig t;
  auto cases = load_presets(std::string(RODCARRY_SOURCE_DIR) + "/assets/presets/cases.toml", t);
  ASSERT_EQ(cases.size(), 9u);
  for (const auto& c : cases) {
    EXPECT_FALSE(c.name.empty());
    EXPECT_FALSE(check_start(t, c.start)) << c.name;
  }
  // Case 3 gives its headings; case 1 gets the default (perpendicular, φ + π/2).
  EXPECT_NEAR(cases[2].start.theta1, -kPi / 2, 1e-12);
  EXPECT_NEAR(cases[0].start.theta1, kPi / 2, 1e-12);
}

TEST(Presets, MalformedEntriesNameTheFileAndTheEntry) {
  const std::string ok = "[[case]]\nname = \"a\"\nx = 0.0\ny = 0.0\nphi = 0.0\n";
  std::string path =
      write_temp("missing.toml", ok + "[[case]]\nname = \"b\"\nx = 1.0\nphi = 0.0\n");
  std::string msg = error_of(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("entry 2 ('b')"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing 'y'"), std::string::npos) << msg;

  path = write_temp("unknown.toml", "[[case]]\nx = 0.0\ny = 0.0\nphi = 0.0\nspeed = 3\n");
  msg = error_of(path);
  EXPECT_NE(msg.find("entry 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'speed'"), std::string::npos) << msg;

  path = write_temp("wall.toml", ok + "[[case]]\nname = \"c\"\nx = 4.2\ny = 0.0\nphi = 0.0\n");
  msg = error_of(path);
  EXPECT_NE(msg.find("entry 2 ('c')"), std::string::npos) << msg;
  EXPECT_NE(msg.find("robot 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("east wall"), std::string::npos) << msg;

  path = write_temp("syntax.toml", "[[case]\nx = 0\n");
  EXPECT_NE(error_of(path).find(path), std::string::npos);
  EXPECT_NE(error_of("/nonexistent/cases.toml").find("no such file"), std::string::npos);
  path = write_temp("text.toml", "[[case]]\nx = \"zero\"\ny = 0.0\nphi = 0.0\n");
  EXPECT_NE(error_of(path).find("'x' must be a finite number"), std::string::npos);
}

TEST(Presets, SaveThenLoadRoundTrips) {
  std::vector<Preset> in = {{"one \"quoted\"", {1.0, -1.5, 0.25, 0.1, 0.2}},
                            {"two", perpendicular_start(-2, 2, -1.0)}};
  const auto path = scratch::path("roundtrip.toml");
  save_presets(path, in);
  auto out = load_presets(path, TaskConfig{});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].name, in[0].name);
  EXPECT_DOUBLE_EQ(out[0].start.y, -1.5);
  EXPECT_DOUBLE_EQ(out[0].start.theta2, 0.2);
  EXPECT_DOUBLE_EQ(out[1].start.phi, -1.0);
}

TEST(Presets, PoseParsing) {
  InitialCondition ic = parse_pose("1,-2,0.5");
  EXPECT_DOUBLE_EQ(ic.x, 1);
  EXPECT_NEAR(ic.theta1, 0.5 + kPi / 2, 1e-12);
  ic = parse_pose("1,-2,0.5,0.1,0.2");
  EXPECT_DOUBLE_EQ(ic.theta2, 0.2);
  EXPECT_THROW(parse_pose("1,2"), InputError);
  EXPECT_THROW(parse_pose("1,x,3"), InputError);
  EXPECT_THROW(parse_pose("1,2,3,4"), InputError);
  EXPECT_THROW(parse_pose("1,2,nan"), InputError);
}

TEST(Presets, PoseAnglesMayBeGivenInDegrees) {
  // The app's fields show degrees; --pose takes them with a "deg" suffix.
  const InitialCondition rad =
      parse_pose("1,-2,1.5707963267948966,3.141592653589793,-0.7853981633974483");
  const InitialCondition deg = parse_pose("1,-2,90deg,180deg,-45deg");
  EXPECT_NEAR(deg.phi, rad.phi, 1e-12);
  EXPECT_NEAR(deg.theta1, rad.theta1, 1e-12);
  EXPECT_NEAR(deg.theta2, rad.theta2, 1e-12);
  EXPECT_NEAR(parse_pose("0,0,30deg").theta1, 120 * kPi / 180,
              1e-12);  // headings default to phi + 90°
  EXPECT_NEAR(parse_pose("0,0,0,0.5,270deg").theta2, -kPi / 2, 1e-12);  // wrapped to (-pi, pi]
  EXPECT_THROW(parse_pose("1deg,2,0"), InputError);                     // x and y are metres
  EXPECT_THROW(parse_pose("1,2,deg"), InputError);
  EXPECT_THROW(parse_pose("1,2,90 deg"), InputError);
  EXPECT_THROW(parse_pose("1,2,90degdeg"), InputError);
  EXPECT_NEAR(parse_pose("+1,-2,+90deg").phi, kPi / 2,
              1e-12);  // a leading plus, as a user may type it
  EXPECT_DOUBLE_EQ(parse_pose("+1,-2,+90deg").x, 1);
  EXPECT_THROW(parse_pose("+-1,2,0"), InputError);
  EXPECT_THROW(parse_pose("0,-2,0,"),
               InputError);  // a trailing comma is an empty field, as 0,,0 is
  EXPECT_THROW(parse_pose("0,-2,0,0,0,"), InputError);
  EXPECT_THROW(parse_pose("0,-2,1.7e308deg"), InputError);  // finite in degrees, not in radians
  try {
    parse_pose("0,0,90°");
    ADD_FAILURE() << "90° was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("90deg"), std::string::npos)
        << e.what();  // the message shows the form
  }
}
