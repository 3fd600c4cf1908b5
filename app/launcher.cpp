// The `rodcarry` executable: a few lines that need nothing but the C and C++ runtime,
// so that they run before LibTorch is loaded. A background job starts with
// SIGINT ignored, and the dynamic loader's relocation of LibTorch takes a
// few tenths of a second in which no code of the program can run: a SIGINT
// sent then was lost when the program was one executable linked against it.
// Here the handlers go in first (from .preinit_array, before any library's
// constructors), then the program itself, librodcarry_cli.so beside this
// file, is loaded and run; a signal that came during the load is handed on,
// and the command stops as it would for one that came later (exit 130).
#include <dlfcn.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <string>

namespace {
volatile sig_atomic_t g_pending = 0;  // the signal that came during the load, 0 if none

void on_early_signal(int sig) { g_pending = sig; }

void install_early_handlers(int, char**, char**) {
  struct sigaction sa = {};
  sa.sa_handler = on_early_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  struct sigaction hup = {};
  if (sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler != SIG_IGN)
    sigaction(SIGHUP, &sa, nullptr);
}
__attribute__((section(".preinit_array"),
               used)) void (*const preinit_handlers)(int, char**, char**) = install_early_handlers;

// The folder of this executable, with its trailing '/'.
std::string own_folder() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  std::string path(buf, static_cast<size_t>(n));
  return path.substr(0, path.rfind('/') + 1);
}
}  // namespace

int main(int argc, char** argv) {
  install_early_handlers(argc, argv, nullptr);  // again, for a toolchain without .preinit_array
  const std::string lib = own_folder() + "librodcarry_cli.so";
  // RTLD_GLOBAL: Open MPI's own plugins look up its symbols in the global scope.
  void* handle = dlopen(lib.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (!handle) {
    std::fprintf(stderr, "rodcarry: cannot load the program (%s): %s\n", lib.c_str(), dlerror());
    return 1;
  }
  using Entry = int (*)(int, char**, int);
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "rodcarry_cli_main"));
  if (!entry) {
    std::fprintf(stderr, "rodcarry: %s has no rodcarry_cli_main: %s\n", lib.c_str(), dlerror());
    return 1;
  }
  return entry(argc, argv, static_cast<int>(g_pending));
}
