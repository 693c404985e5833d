#include <prtlight/io/safe_write.hpp>

#include <prtlight/core/error.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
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

void replaceAtomically(const std::string& path, const fs::path& target, const unsigned char* data,
                       std::size_t size, const struct stat* existing) {
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) fail(path, "no such folder \"" + folder.string() + "\"");
  static thread_local std::mt19937_64 rng(std::random_device{}());
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = folder / ("." + target.filename().string() + ".tmp" + std::to_string(rng() % 1000000007));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) fail(path, lastError());
  }
  if (fd < 0) fail(path, "cannot create a temporary file beside it");
  auto abandon = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(path, std::strerror(err));
  };
  if (!writeAll(fd, data, size)) abandon(errno);
  if (existing && ::fchmod(fd, existing->st_mode & 07777) != 0) abandon(errno);
  if (::fsync(fd) != 0) abandon(errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, std::strerror(err));
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(path, std::strerror(err));
  }
  // The rename is durable once the folder is synced; a failure here loses nothing already written.
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

} // namespace

void saveBytes(const std::string& path, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  if (path.empty()) throw Error("cannot write an empty path");
  if (path == "-") {
    if (!writeAll(STDOUT_FILENO, bytes, size)) fail("-", lastError());
    return;
  }
  const fs::path target = resolveLinks(path);
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) {
    if (errno != ENOENT) fail(path, lastError());
    replaceAtomically(path, target, bytes, size, nullptr);
    return;
  }
  if (S_ISDIR(st.st_mode)) fail(path, "it is a folder");
  if (S_ISREG(st.st_mode))
    replaceAtomically(path, target, bytes, size, &st);
  else
    writeInPlace(path, target, bytes, size);
}

void saveText(const std::string& path, const std::string& text) {
  saveBytes(path, text.data(), text.size());
}

OutputLock::OutputLock(const std::string& outputPath) {
  if (outputPath.empty() || outputPath == "-") return;
  const fs::path target = resolveLinks(outputPath);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return;
  lockPath_ = target.string() + ".lock";
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(lockPath_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0)
      fail(outputPath, "cannot create its lock file \"" + lockPath_ + "\": " + lastError());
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
    if (::fstat(fd, &held) == 0 && ::stat(lockPath_.c_str(), &current) == 0 &&
        held.st_ino == current.st_ino && held.st_dev == current.st_dev) {
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  fail(outputPath, "cannot take its lock file \"" + lockPath_ + "\"");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(lockPath_.c_str());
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
