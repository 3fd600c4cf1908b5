#pragma once
// Shared by the libFuzzer targets (docs/fuzzing.md). A target hands the
// fuzzer's bytes to the function the program calls; a clean refusal (the
// project's InputError, or an IoError where the file is at fault) is
// success. Any other exception is a finding: it is printed and the process
// aborts, so libFuzzer saves the input (crashes, sanitizer reports, hangs and
// memory over -rss_limit_mb are findings by themselves).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/sim/error.h"
#include "core/sim/files.h"

namespace rodcarry::fuzz {

inline std::string as_text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A directory of this process's own on tmpfs (/dev/shm, else the temp dir),
// made once and removed at exit.
inline const std::string& scratch() {
  // Never destroyed: the exit handler that removes it runs after static destructors.
  static const std::string* dir = [] {
    std::error_code ec;
    std::filesystem::path base = "/dev/shm";
    if (!std::filesystem::is_directory(base, ec)) base = std::filesystem::temp_directory_path();
    auto d = base / ("rodcarry-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(*dir, e);
    });
    return new std::string(d.string());
  }();
  return *dir;
}

inline void write_bytes(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

[[noreturn]] inline void finding(const char* kind, const char* what) {
  std::fprintf(stderr, "\nFINDING: %s: %s\n", kind, what);
  std::fflush(stderr);
  std::abort();
}

// Runs `f`; an InputError is a refusal, anything else thrown is a finding.
template <class F>
void expect_clean(F&& f, bool io_error_is_refusal = false) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const IoError& e) {
    if (!io_error_is_refusal) finding("IoError", e.what());
  } catch (const std::exception& e) {
    finding("uncaught exception other than InputError", e.what());
  } catch (...) {
    finding("uncaught exception", "not a std::exception");
  }
}

}  // namespace rodcarry::fuzz
