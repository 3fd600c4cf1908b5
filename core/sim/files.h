#pragma once
// Every file rodcarry writes goes through here (docs/design.md §7):
// - whole files are written to a unique temporary name beside the target,
//   every write and the close checked, fsynced, then renamed over the target
//   (and the directory fsynced), so a crash or a full disk never leaves a
//   half-written file and never touches the old one;
// - logs (progress.csv) are appended with checked writes;
// - a run directory is locked by the process that trains in it.
// A failure of the machine (full disk, I/O error) is an IoError (exit 1); a
// path the user gave that cannot be used is an InputError (exit 2).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/sim/error.h"

namespace rodcarry {

// The environment failed us: a write, fsync or rename did not succeed.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `contents` to `path` atomically. Throws InputError if the directory
// is missing or not writable, IoError (naming the path and the OS error) if
// the write fails; the old file is then untouched and no temporary is left.
void write_file_atomically(const std::string& path, std::string_view contents);

// Checks that `path` could be created (its directory exists and is writable),
// without creating it. Throws InputError naming the path.
void check_writable(const std::string& path);

// An output file given with `flag`: its name must end in `ext` (".png") after
// at least one character, else InputError "<flag> <path>: expected a <ext>
// file"; then as check_writable.
void check_output_file(const std::string& flag, const std::string& path, const std::string& ext);

// Reads a regular file of at most `max_bytes`. Throws InputError naming the
// path when it is missing, not a regular file (a directory, a device, a
// symlink loop) or larger than the limit.
std::string read_file(const std::string& path, int64_t max_bytes, const std::string& what);

// Removes `name.tmp.<pid>` leftovers of killed writers in `dir` (not
// recursive); with `name`, only that name's (in a directory that is not
// rodcarry's own, say).
void remove_stale_temporaries(const std::string& dir, const std::string& name = "");

// Replaces directory `target` by `staged` (a complete directory beside it):
// the old one is moved aside, the new one renamed into place, the old one
// removed. A crash in between leaves either the old or the new directory, or
// (only between the two renames) neither, never a mixture.
void replace_directory(const std::string& staged, const std::string& target);

// A file opened for appending; every write is checked (IoError on failure).
class AppendFile {
 public:
  AppendFile() = default;
  // Opens (creating it if needed). Throws InputError if it cannot be opened.
  explicit AppendFile(const std::string& path);
  ~AppendFile();
  AppendFile(AppendFile&& o) noexcept;
  AppendFile& operator=(AppendFile&& o) noexcept;
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  void append(std::string_view text);
  void sync();  // fsync: what was appended is on disk
  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

// An exclusive lock on `dir`/lock (flock), held while the object lives. The
// file records the holder's pid. Throws InputError naming the holder if
// another process holds it.
class DirLock {
 public:
  DirLock() = default;
  explicit DirLock(const std::string& dir);
  ~DirLock();
  DirLock(DirLock&& o) noexcept;
  DirLock& operator=(DirLock&& o) noexcept;
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  bool held() const { return fd_ >= 0; }
  // Releases the lock; the lock file goes too when this lock made it (a
  // refused command leaves the directory as it found it).
  void discard();

 private:
  int fd_ = -1;
  bool created_ = false;  // the lock file did not exist before
  std::string path_;
};

}  // namespace rodcarry
