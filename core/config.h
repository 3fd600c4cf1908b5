#pragma once
// All tunable numbers of rodcarry, as plain structs with defaults. Loading,
// `--set key=value` overrides, validation and writing the resolved `config.toml`
// all go through one schema (config.cpp: `schema()`), so a key is declared once
// with its range and its one-line documentation.
#include <string>
#include <vector>

namespace rodcarry {

// The task of SPEC §1. Geometry is in metres, the room interior is [-5, 5]².
struct TaskConfig {
  double room_half_size = 5.0;      // half the interior side of the square room
  double wall_thickness = 1.0;      // walls are this thick; outer faces at ±(half + thickness)
  double door_width = 2.0;          // doorway in the south wall, centred at x = 0
  double robot_radius = 0.25;       // chassis disc radius
  double robot_mass = 3.6;          // whole robot: chassis, wheels, caster and hat
  double wheel_radius = 0.09;       // drive wheel radius
  double wheel_separation = 0.25;   // distance between the two drive wheels
  double wheel_torque_limit = 1.0;  // N·m per wheel; bounds the tracking force
  double lateral_friction = 1.0;    // μ bounding the sideways (no-slip) friction impulse
  double rod_length = 2.0;          // between the two robot centres
  double rod_radius = 0.02;         // half thickness of the rod
  double rod_mass = 0.04;           // rod mass
  double linear_speed = 1.5;        // |v| commanded by every action
  double turn_rate = 1.0471975511965976;  // |ω| commanded by every action (π/3)
  double control_period = 0.05;     // seconds per environment step (20 Hz)
  int substeps = 10;                // physics sub-steps per environment step (5 ms each)
  int velocity_iterations = 12;     // Box2D velocity solver iterations per sub-step
  int position_iterations = 6;      // Box2D position solver iterations per sub-step
  int horizon = 1000;               // steps before truncation
  double start_clearance = 0.2;     // minimum gap between a robot disc and any wall at start
  std::string reward = "dense";     // "dense" (+400 / -100 / -0.1) or "sparse" (1 / 0)
  double reward_success = 400.0;    // dense reward when the assembly is out
  double reward_wall = -100.0;      // dense reward when a robot touches a wall
  double reward_step = -0.1;        // dense reward on every other step
};

struct Config {
  TaskConfig task;
};

// Loads a TOML file over the defaults. Unknown keys, wrong types and values out
// of range throw InputError naming the file, the key and what is accepted.
Config load_config(const std::string& path);

// Applies one `key=value` override (the form of `--set`).
void apply_override(Config& config, const std::string& assignment);

// Checks every field against its range (also run after load and overrides).
void validate(const Config& config);

// The fully resolved config as TOML, every key with its comment.
std::string to_toml(const Config& config);

// Markdown table of every key: name, default, accepted values, meaning.
std::string config_reference();

// Every key of the schema, dotted ("task.horizon").
std::vector<std::string> config_keys();

}  // namespace rodcarry
