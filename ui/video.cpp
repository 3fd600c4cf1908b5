#include "ui/video.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/sim/error.h"
#include "core/sim/files.h"

namespace rodcarry::ui {

namespace fs = std::filesystem;

namespace {
// waitpid(pid), again each time a signal interrupts it (the app's stop
// handlers are installed without SA_RESTART, so a Ctrl-C while ffmpeg
// finishes the file would otherwise end the wait early): the child's status,
// or -1 when it cannot be waited for.
int wait_for_exit(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return -1;
  return st;
}
}  // namespace

std::string find_ffmpeg() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  size_t at = 0;
  while (at <= dirs.size()) {
    const size_t colon = dirs.find(':', at);
    const std::string dir =
        dirs.substr(at, colon == std::string::npos ? std::string::npos : colon - at);
    if (!dir.empty()) {
      const std::string candidate = dir + "/ffmpeg";
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    if (colon == std::string::npos) break;
    at = colon + 1;
  }
  return "";
}

VideoWriter::VideoWriter(const std::string& path, int width, int height, int fps)
    : path_(path), width_(width), height_(height) {
  check_output_file("--video", path, ".mp4");
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty())
    throw InputError("--video " + path +
                     ": the ffmpeg program is not installed (apt-get install ffmpeg)");
  // What a killed render left beside this file (its .mp4 and .log of a pid
  // that is gone) is removed, as the staging directories of ensemble are.
  const fs::path target(path);
  remove_stale_temporaries(target.parent_path().empty() ? "." : target.parent_path().string(),
                           target.filename().string());
  tmp_ = path + ".tmp." + std::to_string(::getpid()) + ".mp4";
  log_ = path + ".tmp." + std::to_string(::getpid()) + ".log";
  // ffmpeg reads "-x.mp4" as an option and "case:3.mp4" or "file:x.mp4" as a
  // protocol; through its file: protocol every name is the file it names.
  const std::string output = "file:" + tmp_;
  int fds[2];
  if (::pipe(fds) != 0) throw IoError("cannot start ffmpeg: " + std::string(std::strerror(errno)));
  const std::string size = std::to_string(width) + "x" + std::to_string(height),
                    rate = std::to_string(fps);
  std::vector<std::string> args = {ffmpeg,     "-hide_banner", "-loglevel",
                                   "error",    "-nostdin",     "-y",
                                   "-f",       "rawvideo",     "-pix_fmt",
                                   "rgba",     "-s",           size,
                                   "-r",       rate,           "-i",
                                   "pipe:0",   "-vf",          "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",     "libx264",      "-preset",
                                   "veryfast", "-crf",         "20",
                                   "-pix_fmt", "yuv420p",      "-threads",
                                   "1",        "-movflags",    "+faststart",
                                   "-f",       "mp4",          output};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw IoError("cannot start ffmpeg: " + std::string(std::strerror(errno)));
  }
  if (pid_ == 0) {
    // The child: stdin from the pipe, errors to the log; nothing else.
    ::dup2(fds[0], 0);
    ::close(fds[0]);
    ::close(fds[1]);
    const int log = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) {
      ::dup2(log, 1);
      ::dup2(log, 2);
      ::close(log);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[0]);
  pipe_ = fds[1];
  ::fcntl(pipe_, F_SETFD, FD_CLOEXEC);
}

VideoWriter::~VideoWriter() {
  if (!finished_) abandon();
}

void VideoWriter::abandon() {
  if (pipe_ >= 0) ::close(pipe_), pipe_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    wait_for_exit(pid_);
    pid_ = -1;
  }
  ::unlink(tmp_.c_str());
  ::unlink(log_.c_str());
}

void VideoWriter::add(const std::vector<uint8_t>& rgba) {
  if (pipe_ < 0) throw IoError("the video " + path_ + " is already finished");
  if (rgba.size() != size_t(width_) * height_ * 4)
    throw std::runtime_error("a video frame of the wrong size");
  size_t done = 0;
  while (done < rgba.size()) {
    const ssize_t n = ::write(pipe_, rgba.data() + done, rgba.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = errno == EPIPE ? "ffmpeg stopped" : std::strerror(errno);
      abandon();
      finished_ = true;
      throw IoError("cannot write the video " + path_ + ": " + why);
    }
    done += size_t(n);
  }
  ++frames_;
}

void VideoWriter::finish() {
  if (finished_) return;
  finished_ = true;
  ::close(pipe_);
  pipe_ = -1;
  const int st = wait_for_exit(pid_);
  pid_ = -1;
  if (st < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    std::string why;
    try {
      why = read_file(log_, 1 << 16, "ffmpeg log");
    } catch (const std::exception&) {
    }
    why = why.substr(0, why.find('\n'));
    ::unlink(tmp_.c_str());
    ::unlink(log_.c_str());
    throw IoError("ffmpeg could not write " + path_ + (why.empty() ? std::string() : ": " + why));
  }
  ::unlink(log_.c_str());
  // fsync the encoded file, then move it into place.
  const int fd = ::open(tmp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) ::fsync(fd), ::close(fd);
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp_.c_str());
    throw IoError("cannot write " + path_ + ": " + std::strerror(err));
  }
}

}  // namespace rodcarry::ui
