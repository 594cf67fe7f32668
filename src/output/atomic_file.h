// Output files are written to a temporary file beside the target and renamed
// over it only when complete, so a failed or interrupted run never leaves a
// half-written file, and an existing file is replaced atomically.
#pragma once

#include <string>

namespace aobox {

class AtomicOutputFile {
 public:
  // Creates the temporary file. Throws aobox::Error (io) when the target's
  // folder is missing or not writable.
  explicit AtomicOutputFile(const std::string& target);
  ~AtomicOutputFile();  // removes the temporary file unless committed
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  const std::string& temp_path() const { return temp_; }
  const std::string& target() const { return target_; }
  // Renames the temporary file onto the target. Throws aobox::Error (io).
  void commit();

 private:
  std::string target_, temp_;
  bool committed_ = false;
};

// Throws aobox::Error (usage) when `output` names the same file as `input`:
// aobox never overwrites its input.
void ensure_not_same_file(const std::string& input, const std::string& output);

// Throws aobox::Error (usage) when two outputs, existing or not, name the
// same file (by folder and name, or by inode when both exist); `options`
// names them in the message ("--report and -o").
void ensure_distinct_outputs(const std::string& a, const std::string& b, const std::string& options);

// Throws aobox::Error (io) unless `path`'s folder exists and is writable, so a
// bake fails before its expensive part rather than after.
void ensure_writable_target(const std::string& path);

}  // namespace aobox

namespace aobox {
// Writes `text` to `path` through an AtomicOutputFile. Throws aobox::Error.
void write_text_file(const std::string& path, const std::string& text);
}  // namespace aobox
