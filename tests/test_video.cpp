#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "core/sim/files.h"
#include "tests/scratch.h"
#include "tests/wait_until.h"
#include "ui/video.h"

using namespace rodcarry;
namespace fs = std::filesystem;

namespace {
volatile sig_atomic_t g_signals = 0;
void on_signal(int) { g_signals = g_signals + 1; }

// The system call the thread `tid` of this process is blocked in, -1 when it
// is running or cannot be read.
long blocked_in(pid_t tid) {
  std::ifstream in("/proc/self/task/" + std::to_string(tid) + "/syscall");
  long nr = -1;
  if (!(in >> nr)) return -1;
  return nr;
}

// Sets an environment variable for the test's length.
struct ScopedEnv {
  std::string name, old;
  bool had;
  ScopedEnv(const char* n, const std::string& value) : name(n) {
    const char* o = std::getenv(n);
    had = o != nullptr;
    if (had) old = o;
    ::setenv(n, value.c_str(), 1);
  }
  ~ScopedEnv() { had ? ::setenv(name.c_str(), old.c_str(), 1) : ::unsetenv(name.c_str()); }
};

// A handler of SIGUSR1 without SA_RESTART (as the app's own stop handlers)
// for the test's length.
struct ScopedHandler {
  struct sigaction old = {};
  bool installed = false;
  ScopedHandler() {
    struct sigaction sa = {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    installed = sigaction(SIGUSR1, &sa, &old) == 0;
  }
  ~ScopedHandler() {
    if (installed) sigaction(SIGUSR1, &old, nullptr);
  }
};
}  // namespace

// The app's stop handlers (SIGINT, SIGTERM, SIGHUP) are installed without
// SA_RESTART, so a Ctrl-C that comes while finish() waits for ffmpeg to
// finish the file interrupts that wait. It must wait on: the file is moved
// into place only once the encoder has written it and exited. The encoder
// here is a stand-in ffmpeg on PATH that reads the frames, says so, and
// writes the file only when the test lets it.
TEST(Video, ASignalWhileFinishWaitsForTheEncoderDoesNotEndTheWait) {
  const std::string dir = scratch::path("video_signal");
  fs::create_directories(dir + "/bin");
  const std::string fake = dir + "/bin/ffmpeg";
  {
    std::ofstream s(fake);
    s << "#!/bin/sh\n"
         "for a; do out=$a; done\n"  // the last argument, file:PATH
         "cat > /dev/null\n"
         ": > \"$RODCARRY_TEST_DIR/eof\"\n"
         "n=0\n"
         "while [ ! -e \"$RODCARRY_TEST_DIR/go\" ] && [ $n -lt 3000 ]; do sleep 0.01; n=$((n + "
         "1)); "
         "done\n"
         "printf encoded > \"${out#file:}\"\n";
  }
  ASSERT_EQ(::chmod(fake.c_str(), 0755), 0);
  const char* path = std::getenv("PATH");
  ScopedEnv env_path("PATH", dir + "/bin:" + (path ? path : "/usr/bin:/bin"));
  ScopedEnv env_dir("RODCARRY_TEST_DIR", dir);
  ASSERT_EQ(ui::find_ffmpeg(), fake);

  {
    std::ifstream self("/proc/self/syscall");  // this thread, in its read
    long nr = -1;
    if (!(self >> nr)) GTEST_SKIP() << "no /proc/self/syscall here to see a thread wait in";
  }
  ScopedHandler handler;
  ASSERT_TRUE(handler.installed);

  const std::string out = dir + "/out.mp4";
  ui::VideoWriter video(out, 4, 4, 10);
  video.add(std::vector<uint8_t>(4 * 4 * 4, 0));
  std::atomic<pid_t> tid{0};
  std::atomic<bool> returned{false};
  std::string error;
  std::thread finisher([&] {
    tid = pid_t(::syscall(SYS_gettid));
    try {
      video.finish();
    } catch (const std::exception& e) {
      error = e.what();
    }
    returned = true;
  });
  // The encoder has all the frames and finish() waits for it to exit.
  const bool waiting = test_util::wait_until(
      [&] { return fs::exists(dir + "/eof") && tid != 0 && blocked_in(tid) == SYS_wait4; }, 20);
  EXPECT_TRUE(waiting) << "finish() never waited in wait4";
  if (waiting) {
    ::pthread_kill(finisher.native_handle(), SIGUSR1);
    // The signal is taken; then finish() is either waiting again or (wrongly) returned.
    EXPECT_TRUE(test_util::wait_until(
        [&] { return g_signals > 0 && (returned || blocked_in(tid) == SYS_wait4); }, 20));
    EXPECT_FALSE(returned) << "finish() returned while the encoder ran: " << error;
  }
  std::ofstream(dir + "/go").put('\n');
  finisher.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(read_file(out, 1 << 16, "the video"), "encoded");
}
