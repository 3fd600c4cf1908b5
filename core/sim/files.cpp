#include "core/sim/files.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace rodcarry {

namespace fs = std::filesystem;

namespace {

std::atomic<uint64_t> g_temp_counter{0};

std::string os_error(int err) { return std::strerror(err); }

std::string parent_of(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

void fsync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the rename itself has happened
  ::fsync(fd);
  ::close(fd);
}

// Writes all of `data` to fd; returns 0 or the errno of the failure.
int write_all(int fd, std::string_view data) {
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    done += size_t(n);
  }
  return 0;
}

std::string temporary_name(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(g_temp_counter.fetch_add(1));
}

// The checks of a target path that need no file to be made.
void check_target(const std::string& path) {
  if (path.empty()) throw InputError("an empty path is not a file name");
  const fs::path p(path);
  const std::string dir = parent_of(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw InputError(path + " is a directory, not a file");
  if (!fs::is_directory(dir, ec)) throw InputError(path + ": directory " + dir + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(path + ": directory " + dir + " is not writable");
}

}  // namespace

void check_writable(const std::string& path) {
  check_target(path);
  // access() says yes to root everywhere (/proc, /sys, a read-only mount), and
  // knows nothing of name lengths: make the temporary a write would make.
  const std::string tmp = temporary_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOSPC || err == EIO || err == EDQUOT)
      throw IoError("cannot write " + path + ": " + os_error(err));
    throw InputError(path + ": cannot be created (" + os_error(err) + ")");
  }
  ::close(fd);
  ::unlink(tmp.c_str());
}

void check_output_file(const std::string& flag, const std::string& path, const std::string& ext) {
  const std::string name = fs::path(path).filename().string();  // "DIR/.png" has no name
  if (name.size() <= ext.size() || name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
    throw InputError(flag + " " + path + ": expected a " + ext + " file");
  check_writable(path);
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  check_target(path);
  const std::string tmp = temporary_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("cannot write " + path + ": " + os_error(errno));
  int err = write_all(fd, contents);
  if (!err && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && !err) err = errno;
  if (!err && ::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err) {
    ::unlink(tmp.c_str());
    throw IoError("cannot write " + path + ": " + os_error(err));
  }
  fsync_directory(parent_of(path));
}

std::string read_file(const std::string& path, int64_t max_bytes, const std::string& what) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError(what + " " + path + ": " + ec.message());
  if (!fs::exists(status)) throw InputError(what + " " + path + ": no such file");
  if (!fs::is_regular_file(status)) throw InputError(what + " " + path + ": not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(what + " " + path + ": " + ec.message());
  if (int64_t(size) > max_bytes)
    throw InputError(what + " " + path + " is " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(max_bytes) + " accepted");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(what + " " + path + ": " + os_error(errno));
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw InputError(what + " " + path + ": " + os_error(err));
    }
    if (n == 0) break;
    out.append(buf, size_t(n));
    if (int64_t(out.size()) > max_bytes) {
      ::close(fd);
      throw InputError(what + " " + path + " is larger than the " + std::to_string(max_bytes) +
                       " bytes accepted");
    }
  }
  ::close(fd);
  return out;
}

void remove_stale_temporaries(const std::string& dir, const std::string& only) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    // With `only`, the name is only's own temporary: "<only>.tmp.<pid>...",
    // also when `only` itself holds ".tmp.".
    const auto at = only.empty()
                        ? name.find(".tmp.")
                        : (name.rfind(only + ".tmp.", 0) == 0 ? only.size() : std::string::npos);
    if (at == std::string::npos) continue;
    const char* digits = name.c_str() + at + 5;
    if (*digits < '0' || *digits > '9') continue;  // not a pid: not a temporary of ours
    const long pid = std::atol(digits);
    const bool alive =
        pid > 0 && (pid == ::getpid() || ::kill(pid_t(pid), 0) == 0 || errno == EPERM);
    if (alive) continue;  // a writer that is still at work
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

void replace_directory(const std::string& staged, const std::string& target) {
  std::error_code ec;
  const std::string old = target + ".old.tmp." + std::to_string(::getpid());
  fs::remove_all(old, ec);
  const bool had = fs::exists(target, ec);
  if (had && ::rename(target.c_str(), old.c_str()) != 0)
    throw IoError("cannot replace " + target + ": " + os_error(errno));
  if (::rename(staged.c_str(), target.c_str()) != 0) {
    const int err = errno;
    if (had) ::rename(old.c_str(), target.c_str());
    throw IoError("cannot replace " + target + ": " + os_error(err));
  }
  fsync_directory(parent_of(target));
  if (had) fs::remove_all(old, ec);
}

AppendFile::AppendFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError("cannot open " + path + " for appending: " + os_error(errno));
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

AppendFile::AppendFile(AppendFile&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) {
  o.fd_ = -1;
}

AppendFile& AppendFile::operator=(AppendFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

void AppendFile::append(std::string_view text) {
  if (const int err = write_all(fd_, text))
    throw IoError("cannot append to " + path_ + ": " + os_error(err));
}

void AppendFile::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0)
    throw IoError("cannot write " + path_ + ": " + os_error(errno));
}

DirLock::DirLock(const std::string& dir) : path_((fs::path(dir) / "lock").string()) {
  const std::string& path = path_;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  created_ = fd_ >= 0;
  if (fd_ < 0 && errno == EEXIST) fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError("cannot lock " + dir + ": " + os_error(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      const long pid = n > 0 ? std::atol(buf) : 0;
      throw InputError(dir + " is in use by " +
                       (pid > 0 ? "process " + std::to_string(pid) : "another process") +
                       " (it holds " + path + ")");
    }
    throw InputError("cannot lock " + dir + ": " + os_error(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)::pwrite(fd_, pid.data(), pid.size(), 0);
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

DirLock::DirLock(DirLock&& o) noexcept
    : fd_(o.fd_), created_(o.created_), path_(std::move(o.path_)) {
  o.fd_ = -1;
}

DirLock& DirLock::operator=(DirLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    created_ = o.created_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

void DirLock::discard() {
  if (fd_ < 0) return;
  if (created_) ::unlink(path_.c_str());  // while held: no other process has it
  ::close(fd_);
  fd_ = -1;
}

}  // namespace rodcarry
