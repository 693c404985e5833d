#include <prtlight/io/safe_write.hpp>

#include <prtlight/core/error.hpp>

#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <random>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace prtlight::io {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw Error("cannot write \"" + path + "\": " + why);
}

std::string lastError() {
  return std::strerror(errno);
}

// Paths a signal handler removes: the temporaries being written and this process's lock files.
// Fixed slots of fixed size, so the handler needs no allocation and no lock (unlink is
// async-signal-safe); a path too long for a slot, or a full table, is simply not cleaned up.
struct CleanupSlot {
  std::atomic<bool> used{false};
  char path[PATH_MAX];
};
std::array<CleanupSlot, 64> cleanupSlots;
std::mutex cleanupSlotsMutex;

extern "C" void removeTemporariesAndReraise(int signal) {
  for (CleanupSlot& slot : cleanupSlots)
    if (slot.used.load(std::memory_order_acquire)) ::unlink(slot.path);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(signal, &dfl, nullptr);
  ::raise(signal);
}

// A path removed if the process is ended by SIGINT, SIGTERM or SIGHUP while it is registered.
class CleanupOnSignal {
public:
  explicit CleanupOnSignal(const std::string& path) {
    installCleanupOnSignals();
    if (path.size() >= PATH_MAX) return;
    const std::lock_guard<std::mutex> hold(cleanupSlotsMutex);
    for (std::size_t i = 0; i < cleanupSlots.size(); ++i)
      if (!cleanupSlots[i].used.load(std::memory_order_relaxed)) {
        std::memcpy(cleanupSlots[i].path, path.c_str(), path.size() + 1);
        cleanupSlots[i].used.store(true, std::memory_order_release);
        slot_ = int(i);
        return;
      }
  }
  ~CleanupOnSignal() { release(); }
  CleanupOnSignal(const CleanupOnSignal&) = delete;
  CleanupOnSignal& operator=(const CleanupOnSignal&) = delete;
  CleanupOnSignal(CleanupOnSignal&& o) noexcept : slot_(o.slot_) { o.slot_ = -1; }
  // The path is renamed or removed by its owner: a signal must no longer remove it.
  void release() {
    if (slot_ < 0) return;
    cleanupSlots[std::size_t(slot_)].used.store(false, std::memory_order_release);
    slot_ = -1;
  }

private:
  int slot_ = -1;
};

constexpr std::size_t kNameMax = NAME_MAX;

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Writes everything or returns false with errno set (short writes and EINTR are retried).
bool writeAll(int fd, const unsigned char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      if (k == 0) errno = EIO;
      return false;
    }
    p += k;
    n -= std::size_t(k);
  }
  return true;
}

// Follows a chain of symlinks to the path they finally name (which may not exist yet).
fs::path resolveLinks(const std::string& path) {
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) fail(path, "cannot read the symlink: " + ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  fail(path, "too many levels of symbolic links");
}

void writeInPlace(const std::string& path, const fs::path& target, const unsigned char* data,
                  std::size_t size) {
  // O_NONBLOCK so that a FIFO nobody reads is an error (ENXIO) instead of a wait.
  const int fd = ::open(target.c_str(), O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail(path, errno == ENXIO ? std::string("nothing is reading it") : lastError());
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  const bool wrote = writeAll(fd, data, size);
  const int writeErrno = errno;
  if (::close(fd) != 0 && wrote) fail(path, lastError());
  if (!wrote) fail(path, std::strerror(writeErrno));
}

fs::path folderOf(const fs::path& target) {
  return target.parent_path().empty() ? fs::path(".") : target.parent_path();
}

// A written, synced temporary beside its target, waiting to be renamed over it.
struct StagedFile {
  std::string path; // as the user named it, for messages
  fs::path target, tmp;
  CleanupOnSignal cleanup;
};

StagedFile stage(const std::string& path, const fs::path& target, const unsigned char* data,
                 std::size_t size, const struct stat* existing) {
  const fs::path folder = folderOf(target);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) fail(path, "no such folder \"" + folder.string() + "\"");
  static thread_local std::mt19937_64 rng(std::random_device{}());
  // "." NAME ".tmp" DIGITS, the name cut so that the whole stays within NAME_MAX.
  const std::string name = target.filename().string().substr(0, kNameMax - 15);
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = folder / ("." + name + ".tmp" + std::to_string(rng() % 1000000007));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) fail(path, lastError());
  }
  if (fd < 0) fail(path, "cannot create a temporary file beside it");
  CleanupOnSignal cleanup(tmp.string());
  auto abandon = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, std::strerror(err));
  };
  // Fault injection for the signal tests: this signal arrives halfway through the write.
  if (const char* fault = std::getenv("PRTLIGHT_FAULT_SIGNAL_DURING_WRITE")) {
    if (!writeAll(fd, data, size / 2)) abandon(errno);
    ::raise(std::atoi(fault));
    if (!writeAll(fd, data + size / 2, size - size / 2)) abandon(errno);
  } else if (!writeAll(fd, data, size)) {
    abandon(errno);
  }
  if (existing && ::fchmod(fd, existing->st_mode & 07777) != 0) abandon(errno);
  if (::fsync(fd) != 0) abandon(errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, std::strerror(err));
  }
  return {path, target, tmp, std::move(cleanup)};
}

void discard(StagedFile& f) {
  ::unlink(f.tmp.c_str());
  f.cleanup.release();
}

void commit(StagedFile& f) {
  if (::rename(f.tmp.c_str(), f.target.c_str()) != 0) {
    const int err = errno;
    discard(f);
    fail(f.path, std::strerror(err));
  }
  f.cleanup.release();
  // The rename is durable once the folder is synced; a failure here loses nothing already written.
  const int dir = ::open(folderOf(f.target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

// How one output is written: replaced through a temporary (regular or absent targets), or in
// place ("-", devices, FIFOs).
struct Destination {
  fs::path target;
  bool inPlace = false, exists = false;
  struct stat st {};
};

Destination destinationOf(const std::string& path) {
  if (path.empty()) throw Error("cannot write an empty path");
  Destination d;
  if (path == "-") {
    d.inPlace = true;
    return d;
  }
  d.target = resolveLinks(path);
  if (::stat(d.target.c_str(), &d.st) != 0) {
    if (errno != ENOENT) fail(path, lastError());
    return d;
  }
  d.exists = true;
  if (S_ISDIR(d.st.st_mode)) fail(path, "it is a folder");
  d.inPlace = !S_ISREG(d.st.st_mode);
  return d;
}

void writeTo(const std::string& path, const Destination& d, const unsigned char* bytes,
             std::size_t size) {
  if (path == "-") {
    if (!writeAll(STDOUT_FILENO, bytes, size)) fail("-", lastError());
  } else if (d.inPlace) {
    writeInPlace(path, d.target, bytes, size);
  } else {
    StagedFile f = stage(path, d.target, bytes, size, d.exists ? &d.st : nullptr);
    commit(f);
  }
}

} // namespace

void saveBytes(const std::string& path, const void* data, std::size_t size) {
  writeTo(path, destinationOf(path), static_cast<const unsigned char*>(data), size);
}

void saveAll(const std::vector<PendingOutput>& outputs) {
  std::vector<Destination> destinations;
  for (const PendingOutput& o : outputs) destinations.push_back(destinationOf(o.path));
  std::vector<StagedFile> staged;
  try {
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const Destination& d = destinations[i];
      if (!d.inPlace)
        staged.push_back(stage(outputs[i].path, d.target, outputs[i].bytes.data(),
                               outputs[i].bytes.size(), d.exists ? &d.st : nullptr));
    }
  } catch (...) {
    for (StagedFile& f : staged) discard(f);
    throw;
  }
  for (std::size_t i = 0; i < staged.size(); ++i) {
    try {
      commit(staged[i]);
    } catch (...) {
      for (std::size_t k = i + 1; k < staged.size(); ++k) discard(staged[k]);
      throw;
    }
  }
  for (std::size_t i = 0; i < outputs.size(); ++i)
    if (destinations[i].inPlace)
      writeTo(outputs[i].path, destinations[i], outputs[i].bytes.data(), outputs[i].bytes.size());
}

void checkOutputPath(const std::string& path, const std::string& what) {
  const std::string head = what.empty() ? "" : what + ": ";
  try {
    const Destination d = destinationOf(path);
    if (d.inPlace) return;
    const fs::path folder = folderOf(d.target);
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) fail(path, "no such folder \"" + folder.string() + "\"");
    // The temporary is created in the folder and renamed over the target.
    if (::access(folder.c_str(), W_OK) != 0)
      fail(path, "its folder \"" + folder.string() + "\" is not writable (" + lastError() + ")");
  } catch (const Error& e) {
    throw Error(head + e.what());
  }
}

void refuseOutputThatIsInput(const std::string& output, const std::vector<std::string>& inputs,
                             const std::string& what) {
  struct stat out {};
  if (output.empty() || output == "-" || ::stat(output.c_str(), &out) != 0) return;
  if (!S_ISREG(out.st_mode)) return;
  for (const std::string& input : inputs) {
    struct stat in {};
    if (input.empty() || input == "-" || ::stat(input.c_str(), &in) != 0) continue;
    if (in.st_dev == out.st_dev && in.st_ino == out.st_ino)
      throw Error(what + " \"" + output + "\" is the command's input \"" + input +
                  "\": it would be replaced while it is read; write elsewhere");
  }
}

std::string siblingPath(const std::string& path, const std::string& suffix) {
  const fs::path p(path);
  const std::string name = p.filename().string();
  if (name.size() + suffix.size() <= kNameMax) return path + suffix;
  char hash[20];
  std::snprintf(hash, sizeof hash, "~%016llx", static_cast<unsigned long long>(fnv1a(name)));
  const std::string cut = name.substr(0, kNameMax - suffix.size() - 17) + hash + suffix;
  return (p.parent_path() / cut).string();
}

void installCleanupOnSignals() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0) continue;
      // An ignored signal (nohup) stays ignored; a handler the program set stays its own.
      if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
      struct sigaction mine {};
      mine.sa_handler = removeTemporariesAndReraise;
      sigemptyset(&mine.sa_mask);
      ::sigaction(sig, &mine, nullptr);
    }
  });
}

void saveText(const std::string& path, const std::string& text) {
  saveBytes(path, text.data(), text.size());
}

namespace {

// The first bytes of a lock file prtlight made: the only kind it ever removes.
constexpr char kLockMarker[] = "prtlight output lock\n";

bool isPrtlightLock(int fd) {
  char head[sizeof kLockMarker - 1] = {};
  return ::pread(fd, head, sizeof head, 0) == ssize_t(sizeof head) &&
         std::memcmp(head, kLockMarker, sizeof head) == 0;
}

} // namespace

OutputLock::OutputLock(const std::string& outputPath) {
  if (outputPath.empty() || outputPath == "-") return;
  const fs::path target = resolveLinks(outputPath);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return;
  lockPath_ = siblingPath(target.string(), ".lock");
  installCleanupOnSignals();
  for (int attempt = 0; attempt < 100; ++attempt) {
    int fd = ::open(lockPath_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    const bool created = fd >= 0;
    if (created) {
      if (!writeAll(fd, reinterpret_cast<const unsigned char*>(kLockMarker),
                    sizeof kLockMarker - 1)) {
        const int err = errno;
        ::close(fd);
        ::unlink(lockPath_.c_str());
        fail(outputPath, "cannot write its lock file \"" + lockPath_ + "\": " + std::strerror(err));
      }
    } else {
      if (errno != EEXIST)
        fail(outputPath, "cannot create its lock file \"" + lockPath_ + "\": " + lastError());
      // There already: a stale lock of ours, another command's, or a file that is not ours.
      fd = ::open(lockPath_.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
      if (fd < 0 && errno == ENOENT) continue; // its holder removed it: create it anew
      if (fd < 0 && errno == ELOOP)
        fail(outputPath, "its lock file \"" + lockPath_ +
                             "\" is a symbolic link, which prtlight never follows; remove it");
      if (fd < 0)
        fail(outputPath, "cannot open its lock file \"" + lockPath_ + "\": " + lastError());
      struct stat held {};
      if (::fstat(fd, &held) != 0 || !S_ISREG(held.st_mode)) {
        ::close(fd);
        fail(outputPath, "its lock file \"" + lockPath_ + "\" is not a regular file; remove it");
      }
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw Error("\"" + outputPath +
                    "\" is being written by another prtlight command (it holds \"" + lockPath_ +
                    "\"); wait for it to finish, or write elsewhere");
      fail(outputPath, "cannot lock \"" + lockPath_ + "\": " + std::strerror(err));
    }
    // The holder before us may have removed the file after we opened it: then our lock is on a
    // file nobody else sees, so try again on the current one.
    struct stat held {
    }, current{};
    if (::fstat(fd, &held) == 0 && ::lstat(lockPath_.c_str(), &current) == 0 &&
        held.st_ino == current.st_ino && held.st_dev == current.st_dev) {
      fd_ = fd;
      owned_ = created || isPrtlightLock(fd);
      if (owned_) cleanup_ = std::make_shared<CleanupOnSignal>(lockPath_);
      return;
    }
    ::close(fd);
  }
  fail(outputPath, "cannot take its lock file \"" + lockPath_ + "\"");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  cleanup_.reset(); // first: a signal from here on must not remove a successor's lock file
  if (owned_) ::unlink(lockPath_.c_str());
  ::close(fd_);
}

void requireRegularFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  const std::string head = "cannot open " + (what.empty() ? "" : what + " ") + "\"" + path + "\": ";
  if (!fs::exists(st)) throw Error(head + "no such file");
  if (fs::is_directory(st)) throw Error(head + "it is a folder");
  if (!fs::is_regular_file(st)) throw Error(head + "not a regular file");
}

} // namespace prtlight::io
