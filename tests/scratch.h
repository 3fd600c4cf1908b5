// Scratch paths for the tests: one directory per test process, under the
// system's temporary directory and named by the process id, removed when the
// process ends. Two copies of the suite (say, a CI run beside a local one) then
// never write into each other's files.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace rodcarry::scratch {

inline const std::filesystem::path& root() {
  struct Root {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("rodcarry_tests_" + std::to_string(::getpid()));
    Root() { std::filesystem::create_directories(path); }
    ~Root() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Root root;
  return root.path;
}

// A path in this process's scratch directory, with nothing at it yet.
inline std::string path(const std::string& name) {
  const std::filesystem::path p = root() / name;
  std::filesystem::remove_all(p);
  return p.string();
}

}  // namespace rodcarry::scratch
