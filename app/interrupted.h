#pragma once
// A Ctrl-C or SIGTERM ended a long job before it had a result: main prints
// the message and exits 130 (the shell's status for SIGINT), whatever the
// command (docs/design.md §6).
#include <stdexcept>
#include <string>

namespace rodcarry {

class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace rodcarry
