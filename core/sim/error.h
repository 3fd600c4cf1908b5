#pragma once
// Errors that come from what a user typed or gave us (flags, config keys, presets,
// poses, model files). The command line turns them into exit status 2 and one line
// on stderr; everything else is a bug and exits 1.
#include <stdexcept>
#include <string>

namespace rodcarry {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace rodcarry
