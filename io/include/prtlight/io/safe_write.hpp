#pragma once
// The one path every output file takes (JSON, images, volumes, checkpoint pieces), so a failed
// write never costs the user what was there before; and the one check of an input path.
#include <cstddef>
#include <string>

namespace prtlight::io {

// Writes `size` bytes to `path`, or throws Error with the reason and leaves the target as it was.
// - A regular or absent target: a temporary sibling (created exclusively), every write and the
//   close checked, fsync, then a rename over the target (mode kept) and a sync of the folder; the
//   temporary file is removed on any error.
// - "-": standard output, every write checked.
// - A symlink: written through to the file it names (the link stays a link).
// - A device or FIFO: written through in place, never replaced (`-o /dev/null` stays a device);
//   a FIFO with no reader is an error, not a wait.
// - A folder, an empty path or a missing parent folder: an error that says so.
void saveBytes(const std::string& path, const void* data, std::size_t size);
void saveText(const std::string& path, const std::string& text);

// Held while a command builds one output from several files (a checkpointed bake, a merge): a
// second command aimed at the same output gets an Error at once instead of interleaving with the
// first. An flock on "OUT.lock" beside the output's target, removed on release (so a crash leaves
// at most a stale, unlocked file, which the next command takes over). No lock for "-" and for
// non-regular targets (devices, FIFOs).
class OutputLock {
public:
  explicit OutputLock(const std::string& outputPath);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

private:
  std::string lockPath_;
  int fd_ = -1;
};

// For inputs: throws Error("cannot open <what> \"path\": <why>") unless path is a regular file
// (or a symlink to one), with why one of "no such file", "it is a folder", "not a regular file".
void requireRegularFile(const std::string& path, const std::string& what);

} // namespace prtlight::io
