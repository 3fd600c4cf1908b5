#pragma once
// Files are written to a temporary name beside the target and renamed over it,
// so a crash never leaves a half-written file (SPEC §5).
#include <string>

namespace rodcarry {

// Throws InputError if the directory is not writable.
void write_file_atomically(const std::string& path, const std::string& contents);

// Checks that `path` could be created (its directory exists and is writable),
// without creating it. Throws InputError naming the path.
void check_writable(const std::string& path);

}  // namespace rodcarry
