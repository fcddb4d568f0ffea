#include "common/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace shellsound {
namespace fs = std::filesystem;

void require_writable_output(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir))
    throw InputError("output " + path + ": directory " + dir.string() + " does not exist",
                     "create it first (mkdir -p " + dir.string() + ") or choose another -o path");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError("output " + path + ": directory " + dir.string() + " is not writable",
                     "choose an -o path in a directory you can write to");
  if (fs::is_directory(path))
    throw InputError("output " + path + " is a directory", "give a file name, e.g. " + path + "/out.h5");
  // The rename would replace a device or pipe (as root, `-o /dev/null` would put a regular file
  // in its place), so only regular files are overwritten.
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!ec && fs::exists(st) && !fs::is_regular_file(st))
    throw InputError("output " + path + " exists and is not a regular file (a device, pipe or socket)",
                     "artifacts are written to a temporary file and renamed over the target: give a file path");
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  require_writable_output(path);
  const fs::path target(path);
  const std::string tmp =
      (target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid())))
          .string();
  try {
    write(tmp);
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path + ": cannot open for writing", "choose a writable directory");
    out.write(text.data(), std::streamsize(text.size()));
    out.close();
    if (!out) throw InputError(path + ": writing failed", "free disk space, or choose a writable directory");
  });
}

}  // namespace shellsound
