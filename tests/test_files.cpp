// core/sim/files: atomic whole-file writes, bounded reads, stale temporaries,
// directory replacement, checked appends and the run directory's lock.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/sim/files.h"
#include "tests/scratch.h"

using namespace rodcarry;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
template <class E, class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(Files, AnAtomicWriteReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path dir = scratch::path("files_atomic");
  fs::create_directories(dir);
  const std::string target = (dir / "a.txt").string();
  write_file_atomically(target, "first");
  write_file_atomically(target, std::string(100000, 'x'));
  EXPECT_EQ(slurp(target), std::string(100000, 'x'));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);  // no temporary beside it
  // A missing directory is the user's path: an InputError naming it, and nothing made.
  const std::string missing = (dir / "no" / "b.txt").string();
  EXPECT_NE(error_of<InputError>([&] { write_file_atomically(missing, "x"); }).find(missing),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "no"));
}

TEST(Files, ReadsAreBoundedAndRefuseWhatIsNotARegularFile) {
  const fs::path dir = scratch::path("files_read");
  fs::create_directories(dir);
  const std::string f = (dir / "f").string();
  write_file_atomically(f, "0123456789");
  EXPECT_EQ(read_file(f, 10, "test file"), "0123456789");
  const std::string big = error_of<InputError>([&] { read_file(f, 9, "test file"); });
  EXPECT_NE(big.find(f), std::string::npos) << big;
  EXPECT_NE(error_of<InputError>([&] { read_file(dir.string(), 10, "test file"); }), "no error");
  EXPECT_NE(error_of<InputError>([&] {
              read_file((dir / "none").string(), 10, "test file");
            }).find("none"),
            std::string::npos);
  fs::create_symlink(dir / "loop", dir / "loop");
  EXPECT_NE(error_of<InputError>([&] { read_file((dir / "loop").string(), 10, "test file"); }),
            "no error");
}

TEST(Files, OutputFilesNeedTheirExtensionAndAWritableDirectory) {
  const fs::path dir = scratch::path("files_out");
  fs::create_directories(dir);
  EXPECT_NO_THROW(check_output_file("--out", (dir / "x.png").string(), ".png"));
  EXPECT_NE(error_of<InputError>([&] {
              check_output_file("--out", (dir / "x.jpg").string(), ".png");
            }).find("expected a .png file"),
            std::string::npos);
  EXPECT_NE(
      error_of<InputError>([&] { check_output_file("--out", (dir / ".png").string(), ".png"); }),
      "no error");
  EXPECT_NE(error_of<InputError>([&] { check_writable((dir / "no" / "x.png").string()); }),
            "no error");
  EXPECT_FALSE(fs::exists(dir / "x.png"));  // checks create nothing
}

TEST(Files, StaleTemporariesOfDeadWritersAreRemovedAndOthersKept) {
  const fs::path dir = scratch::path("files_stale");
  fs::create_directories(dir);
  // pid 0x7ffffffe is not a live process; this process's own is.
  write_file_atomically((dir / "m.json.tmp.2147483646").string(), "dead");
  write_file_atomically((dir / ("m.json.tmp." + std::to_string(getpid()))).string(), "mine");
  write_file_atomically((dir / "keep.txt").string(), "keep");
  remove_stale_temporaries(dir.string());
  EXPECT_FALSE(fs::exists(dir / "m.json.tmp.2147483646"));
  EXPECT_TRUE(fs::exists(dir / ("m.json.tmp." + std::to_string(getpid()))));
  EXPECT_TRUE(fs::exists(dir / "keep.txt"));
}

TEST(Files, ReplaceDirectorySwapsInTheStagedOneWhole) {
  const fs::path dir = scratch::path("files_replace");
  fs::create_directories(dir / "target");
  fs::create_directories(dir / "staged");
  write_file_atomically((dir / "target" / "old").string(), "old");
  write_file_atomically((dir / "staged" / "new").string(), "new");
  replace_directory((dir / "staged").string(), (dir / "target").string());
  EXPECT_TRUE(fs::exists(dir / "target" / "new"));
  EXPECT_FALSE(fs::exists(dir / "target" / "old"));
  EXPECT_FALSE(fs::exists(dir / "staged"));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);  // the old directory is gone, nothing aside
}

TEST(Files, AppendsAccumulateAndTheLockHasOneHolder) {
  const fs::path dir = scratch::path("files_append");
  fs::create_directories(dir);
  {
    AppendFile log((dir / "log.csv").string());
    log.append("a,b\n");
    log.append("1,2\n");
    log.sync();
  }
  AppendFile again((dir / "log.csv").string());
  again.append("3,4\n");
  EXPECT_EQ(slurp(dir / "log.csv"), "a,b\n1,2\n3,4\n");
  {
    DirLock first(dir.string());
    EXPECT_TRUE(first.held());
    // A second holder in another process is refused, naming the holder.
    const pid_t child = fork();
    if (child == 0) {
      try {
        DirLock second(dir.string());
        _exit(0);  // took the lock: wrong
      } catch (const InputError& e) {
        _exit(std::string(e.what()).find(std::to_string(getppid())) != std::string::npos ? 3 : 4);
      }
    }
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 3);
  }
  DirLock after(dir.string());  // released with its holder
  EXPECT_TRUE(after.held());
}
