#pragma once
// The one path every output file takes (JSON, images, volumes, checkpoint pieces), so a failed
// write never costs the user what was there before; and the one check of an input path.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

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
// The temporary's name stays within NAME_MAX however long the target's name is, and SIGINT,
// SIGTERM and SIGHUP remove it before the process ends (installCleanupOnSignals).
void saveBytes(const std::string& path, const void* data, std::size_t size);
void saveText(const std::string& path, const std::string& text);

// All of a command's outputs or none: every file is staged as a temporary beside its target
// first, and only when all are staged are they renamed over their targets. A failure before the
// first rename leaves every target as it was. "-", devices and FIFOs are written after the
// regular files are in place.
struct PendingOutput {
  std::string path;
  std::vector<unsigned char> bytes;
};
void saveAll(const std::vector<PendingOutput>& outputs);

// Checks an output path before the work that fills it: not empty, not a folder, its folder
// exists and is writable (or the target is writable in place: "-", a device, a FIFO). Throws Error
// naming `what` ("-o") and the reason. Nothing is created.
void checkOutputPath(const std::string& path, const std::string& what);
// Refuses (Error naming `what`) an output that is one of the command's inputs: the same file
// (device and inode, through links), so that the command never replaces what it reads.
void refuseOutputThatIsInput(const std::string& output, const std::vector<std::string>& inputs,
                             const std::string& what);

// A sibling of `path` named by its file name plus `suffix` ("OUT.lock", "OUT.part0-of-4"); when
// that would exceed NAME_MAX, the name is cut and a hash of the whole name keeps it unique.
std::string siblingPath(const std::string& path, const std::string& suffix);

// SIGINT, SIGTERM and SIGHUP remove the temporaries being written and the lock files this process
// created, then end the process as the signal would have. SIGKILL cannot be caught: its
// temporaries ("." NAME ".tmp" DIGITS) stay until removed by hand. Called by saveBytes and
// OutputLock; idempotent, and it leaves alone a handler the program installed itself.
void installCleanupOnSignals();

// Held while a command writes a volume (every bake, merge and relight): a second command aimed at
// the same output gets an Error at once instead of interleaving with the first. An flock on
// "OUT.lock" beside the output's target, opened with O_NOFOLLOW (a symlink there is refused, never
// followed). The file is created exclusively and marked as prtlight's; on release it is removed
// only when it is prtlight's (created now, or left by a crash), never a file someone else put
// there. No lock for "-" and for non-regular targets (devices, FIFOs).
class OutputLock {
public:
  explicit OutputLock(const std::string& outputPath);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

private:
  std::string lockPath_;
  int fd_ = -1;
  bool owned_ = false;            // prtlight's lock file: removed on release
  std::shared_ptr<void> cleanup_; // removes it on SIGINT, SIGTERM, SIGHUP
};

// For inputs: throws Error("cannot open <what> \"path\": <why>") unless path is a regular file
// (or a symlink to one), with why one of "no such file", "it is a folder", "not a regular file".
void requireRegularFile(const std::string& path, const std::string& what);

} // namespace prtlight::io
