// rodcarry: one binary, one subcommand per job (docs/design.md §6). Each
// subcommand parses its flags, builds core objects and prints results; the
// work itself lives in core/.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <new>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/interrupted.h"
#include "core/sim/error.h"
#include "core/sim/files.h"

namespace {
// Every message is one line: control characters are escaped, a message is cut
// to its first line when it has several (LibTorch appends stack traces), and a
// very long value is shortened in the middle.
std::string one_line(const std::string& text, bool first_line_only) {
  std::string s = first_line_only ? text.substr(0, text.find('\n')) : text;
  std::string out;
  for (unsigned char c : s) {
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += ' ';
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  // A user's value can be huge (a 100 kB --set): each overlong word is cut
  // in its middle, so the words around it that say what is wrong remain.
  auto cut = [](const std::string& w, size_t keep) {
    size_t a = keep, b = w.size() - keep;
    while (a > 0 && (static_cast<unsigned char>(w[a]) & 0xC0) == 0x80) --a;
    while (b < w.size() && (static_cast<unsigned char>(w[b]) & 0xC0) == 0x80) ++b;
    return w.substr(0, a) + "…" + w.substr(b);
  };
  constexpr size_t kWord = 80;
  std::string words;
  for (size_t i = 0; i < out.size();) {
    size_t j = out.find(' ', i);
    if (j == std::string::npos) j = out.size();
    const std::string w = out.substr(i, j - i);
    words += w.size() > kWord ? cut(w, kWord / 2 - 4) : w;
    if (j < out.size()) words += ' ';
    i = j + 1;
  }
  constexpr size_t kMax = 400;
  if (words.size() > kMax) words = cut(words, kMax / 2);
  return words;
}
// LibTorch allocates every update's activations and gradients afresh (256 KB
// and more at batch 256). With glibc's defaults these come from mmap or from
// heap memory trimmed back to the kernel after each free, so each update
// page-faults them in again: 391 k page faults in a 60 k-interaction training,
// which ran at half the speed of the same training started later in the same
// process. Serving blocks up to 32 MB from the heap and keeping up to 256 MB
// of freed memory cut that to 73 k faults and the training from 18-21 s to
// 11 s (docs/learning.md). The numbers computed do not change.
void keep_freed_memory() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 16 << 20);
#endif
}
// What a parse error means to a user, when CLI11's own words mislead: an
// unknown subcommand (CLI11: "A subcommand is required"), or an unknown
// option of a subcommand whose required arguments are missing too (CLI11
// reports only those). `args` are in order.
// The subcommand the arguments (in order) name first, or nullptr.
const CLI::App* named_command(const CLI::App& app, const std::vector<std::string>& args) {
  if (args.empty()) return nullptr;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
    if (s->get_name() == args[0]) return s;
  return nullptr;
}

std::string clearer_parse_error(const CLI::App& app, const std::vector<std::string>& args) {
  if (args.empty()) return "";
  std::string accepted;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    accepted += (accepted.empty() ? "" : ", ") + sub->get_name();
  const CLI::App* sub = named_command(app, args);
  if (!sub) {
    if (args[0] == "-h" || args[0] == "--help") return "";
    return "unknown command '" + args[0] + "' (accepted: " + accepted + "; see rodcarry --help)";
  }
  // The first word that looks like an option and is none of the subcommand's
  // (a value after an option that takes one is not looked at).
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--") break;
    if (a.size() < 2 || a[0] != '-' || (a[1] >= '0' && a[1] <= '9') || a[1] == '.') continue;
    const std::string name = a.substr(0, a.find('='));
    const CLI::Option* opt = sub->get_option_no_throw(name);
    if (!opt && name != "-h" && name != "--help")
      return "unknown option " + name + " for `rodcarry " + sub->get_name() + "` (see rodcarry " +
             sub->get_name() + " --help)";
    if (opt && opt->get_type_size() != 0 && a.find('=') == std::string::npos) ++i;
  }
  return "";
}
}  // namespace

// Called by the `rodcarry` executable (app/launcher.cpp) once it has loaded
// this library; `pending_signal` is a SIGINT, SIGTERM or SIGHUP that came
// while it loaded (0: none), and stops the command as one coming later would.
extern "C" __attribute__((visibility("default"))) int rodcarry_cli_main(int argc, char** argv,
                                                                        int pending_signal) {
  using namespace rodcarry;
  // First: a Ctrl-C or SIGTERM from here on stops cleanly.
  install_signal_handlers();
  if (pending_signal != 0) stop_requested() = true;
  keep_freed_memory();
  CLI::App app{"rodcarry: two robots carry a rod through a doorway, learned with decentralized DQN",
               "rodcarry"};
  app.set_version_flag("--version", std::string("rodcarry ") + RODCARRY_VERSION,
                       "print rodcarry's version and exit");
  app.require_subcommand(1);
  app.fallthrough(false);
  std::vector<std::unique_ptr<Command>> commands = make_commands(app);

  // `rodcarry` alone, or with gui flags only, is `rodcarry gui`.
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || (args[0].size() > 1 && args[0][0] == '-' && args[0] != "-h" &&
                       args[0] != "--help" && args[0] != "--version"))
    args.insert(args.begin(), "gui");
  const std::vector<std::string> in_order = args;
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments reversed
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string clearer = clearer_parse_error(app, in_order);
    if (!clearer.empty()) {
      std::fprintf(stderr, "rodcarry: %s\n", one_line(clearer, false).c_str());
      return 2;
    }
    std::string msg = e.what();
    if (msg.empty()) msg = e.get_name();
    // The help to see is the command's: `rodcarry eval --trials abc` points to `rodcarry eval
    // --help`.
    const CLI::App* sub = named_command(app, in_order);
    const std::string help = sub ? "rodcarry " + sub->get_name() : std::string("rodcarry");
    std::fprintf(stderr, "rodcarry: %s (see %s --help)\n", one_line(msg, false).c_str(),
                 help.c_str());
    return 2;
  }

  // What a command printed must have reached its file: `eval > /dev/full`
  // fails (exit 1) rather than exiting 0 with its result lost.
  auto flushed = [](int status) {
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      const int err = errno;
      // A reader that stopped reading (`rodcarry config | head`) is no failure to report.
      if (err == EPIPE) return status;
      std::fprintf(stderr, "rodcarry: cannot write the standard output: %s\n",
                   std::strerror(err ? err : EIO));
      return status == 0 || status == 2 ? 1 : status;
    }
    return status;
  };
  try {
    for (auto& c : commands)
      if (c->parsed()) return flushed(c->run());
  } catch (const InputError& e) {
    std::fprintf(stderr, "rodcarry: %s\n", one_line(e.what(), false).c_str());
    return 2;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "rodcarry: %s\n", one_line(e.what(), false).c_str());
    return 130;
  } catch (const std::bad_alloc&) {
    // Not a bug and not bad input: the machine ran out (docs/design.md §7).
    std::fprintf(stderr,
                 "rodcarry: out of memory: this machine could not allocate what the command needs "
                 "(a smaller train.replay_size, --trials or fewer jobs at once need less)\n");
    return 1;
  } catch (const IoError& e) {
    std::fprintf(stderr, "rodcarry: %s\n", one_line(e.what(), false).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rodcarry: internal error: %s\n", one_line(e.what(), true).c_str());
    return 1;
  }
  return 2;
}
