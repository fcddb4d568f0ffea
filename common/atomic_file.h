#pragma once
// Artifacts are written atomically: to a temporary name in the same directory, then renamed
// over the target, so the output path only ever holds a complete file.
#include <functional>
#include <string>

namespace shellsound {

// Checks that `path`'s directory exists and is writable; throws InputError naming the fix.
void require_writable_output(const std::string& path);

// Calls write(tmp_path) and renames tmp_path to path; on any exception removes tmp_path and
// rethrows, leaving `path` as it was.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

// The project's one text writer: `text` byte for byte to `path`, atomically. Throws InputError
// naming the path when the file cannot be written (a full disk, a missing permission).
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace shellsound
