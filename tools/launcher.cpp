// `prtlight` itself: a small launcher that loads the CLI (cli_main.cpp) with dlopen: the light
// library (libprtlight_cli_light.so: no image codecs, GL or Embree, so it starts in milliseconds)
// for the commands that need none of them and for the top-level help, the full one
// (libprtlight_cli.so) for the rest (command_table.hpp). The CLI's libraries (OpenImageIO and what
// it pulls in) start threads in their static constructors; linked into the executable, a failure
// there (low memory, `ulimit -v`) ended the process before main with an uncaught std::system_error.
// Loaded here, after the terminate handler is installed, any such failure, and any exception that
// escapes a thread, is one "prtlight: error:" line and exit status 1. Under a tight `ulimit -v`
// those constructors also throw std::bad_alloc (even the handler cannot allocate then) or crash
// (OpenImageIO's string table): the handlers below allocate nothing, and while the library loads
// a crash or a hang is reported the same way.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "command_table.hpp"

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

namespace {

// write(2) only: usable from signal handlers and when memory is exhausted.
void writeAll(const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  while (n > 0) {
    const ssize_t k = ::write(STDERR_FILENO, text, n);
    if (k <= 0) return;
    text += k;
    n -= std::size_t(k);
  }
}

[[noreturn]] void reportAndExit(const char* what) {
  std::fflush(stderr);
  writeAll("prtlight: error: ");
  writeAll(what);
  writeAll("\n");
  std::_Exit(1);
}

[[noreturn]] void onTerminate() {
  const char* what = "the process could not continue (out of memory or threads?)";
  if (std::current_exception()) {
    try {
      throw;
    } catch (const std::bad_alloc&) {
      what = "out of memory";
    } catch (const std::exception& x) {
      // Copied into a fixed buffer: the message may be all that is left of the heap.
      static char buffer[512];
      const char* suffix = " (out of memory or threads?)";
      std::size_t n = 0;
      for (const char* p = x.what(); *p && n + 40 < sizeof buffer; ++p) buffer[n++] = *p;
      for (const char* p = suffix; *p; ++p) buffer[n++] = *p;
      buffer[n] = '\0';
      what = buffer;
    } catch (...) {
    }
  }
  reportAndExit(what);
}

// While the CLI library loads: its libraries' start-up code, not prtlight's, is running.
constexpr const char* kLoadFailure =
    "out of memory while loading the CLI's libraries (their start-up code failed)";
[[noreturn]] void onLoadCrash(int) {
  reportAndExit(kLoadFailure);
}

// A hang while the library loads: log4cplus's start-up, short of memory, has been seen to wait
// for good in pthread_cond_destroy with every signal blocked, so no alarm or SIGTERM gets
// through. A watchdog thread, which has its own signal mask, ends the process instead.
class LoadWatchdog {
public:
  LoadWatchdog() {
    pthread_attr_t attr;
    if (::pthread_attr_init(&attr) != 0) return;
    ::pthread_attr_setstacksize(&attr, 64 * 1024); // little to map when memory is short
    started_ = ::pthread_create(&thread_, &attr, &LoadWatchdog::watch, this) == 0;
    ::pthread_attr_destroy(&attr);
  }
  ~LoadWatchdog() {
    if (!started_) return;
    ::pthread_mutex_lock(&mutex_);
    done_ = true;
    ::pthread_cond_signal(&cond_);
    ::pthread_mutex_unlock(&mutex_);
    ::pthread_join(thread_, nullptr);
  }
  LoadWatchdog(const LoadWatchdog&) = delete;
  LoadWatchdog& operator=(const LoadWatchdog&) = delete;

private:
  static void* watch(void* self) {
    auto* w = static_cast<LoadWatchdog*>(self);
    timespec until{};
    ::clock_gettime(CLOCK_REALTIME, &until);
    until.tv_sec += kSeconds;
    ::pthread_mutex_lock(&w->mutex_);
    int rc = 0;
    while (!w->done_ && rc != ETIMEDOUT)
      rc = ::pthread_cond_timedwait(&w->cond_, &w->mutex_, &until);
    const bool hung = !w->done_;
    ::pthread_mutex_unlock(&w->mutex_);
    if (hung)
      reportAndExit("loading the CLI's libraries did not finish within 30 s (out of memory?)");
    return nullptr;
  }
  static constexpr int kSeconds = 30; // loading takes 0.3 s; far more only when something is stuck
  pthread_t thread_{};
  pthread_mutex_t mutex_ = PTHREAD_MUTEX_INITIALIZER;
  pthread_cond_t cond_ = PTHREAD_COND_INITIALIZER;
  bool done_ = false, started_ = false;
};

// Crashes inside dlopen become one error line (hangs: LoadWatchdog); the defaults are restored
// afterwards so that a crash in prtlight itself stays a crash (and a core file).
class LoadGuard {
public:
  LoadGuard() {
    static char altStack[64 * 1024]; // the handler may run on an exhausted or overflowed stack
    stack_t st{};
    st.ss_sp = altStack;
    st.ss_size = sizeof altStack;
    ::sigaltstack(&st, nullptr);
    struct sigaction crash {};
    crash.sa_handler = onLoadCrash;
    crash.sa_flags = SA_ONSTACK | SA_RESETHAND;
    ::sigaction(SIGSEGV, &crash, &oldSegv_);
    ::sigaction(SIGBUS, &crash, &oldBus_);
  }
  ~LoadGuard() {
    ::sigaction(SIGSEGV, &oldSegv_, nullptr);
    ::sigaction(SIGBUS, &oldBus_, nullptr);
  }
  LoadGuard(const LoadGuard&) = delete;
  LoadGuard& operator=(const LoadGuard&) = delete;

private:
  struct sigaction oldSegv_ {
  }, oldBus_{}, oldAlarm_{};
};

std::string executableFolder() {
  std::vector<char> buf(PATH_MAX + 1, 0);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), PATH_MAX);
  if (n <= 0) return ".";
  std::string path(buf.data(), std::size_t(n));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

} // namespace

int main(int argc, char** argv) {
  std::set_terminate(onTerminate);
  // A file-size limit (`ulimit -f`) then fails the write with EFBIG, which the safe write reports,
  // instead of killing the process half-way.
  std::signal(SIGXFSZ, SIG_IGN);
  const std::string folder = executableFolder();
  const prtlight::cli::CommandInfo* command =
      argc >= 2 ? prtlight::cli::findCommand(argv[1]) : nullptr;
  const std::string name =
      command && command->heavy ? "libprtlight_cli.so" : "libprtlight_cli_light.so";
  // The build tree keeps the libraries beside the executable; an install puts them under lib/.
  const std::string candidates[] = {folder + "/" + name,
                                    folder + "/" PRTLIGHT_CLI_LIBRARY_FROM_BIN "/" + name};
  std::string errors;
  for (const std::string& candidate : candidates) {
    if (::access(candidate.c_str(), R_OK) != 0) continue;
    void* library = nullptr;
    {
      const LoadWatchdog watchdog;
      const LoadGuard guard;
      library = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    }
    if (!library) {
      errors += std::string(" ") + ::dlerror();
      continue;
    }
    using CliMain = int (*)(int, char**);
    auto cliMain = reinterpret_cast<CliMain>(::dlsym(library, "prtlight_cli_main"));
    if (!cliMain) reportAndExit(("\"" + candidate + "\" has no prtlight_cli_main").c_str());
    const int status = cliMain(argc, argv);
    // Leave without running the libraries' exit-time clean-up: every output is complete (written
    // and renamed) by now, and their destructors join thread pools, which can block for good when
    // memory ran out.
    std::fflush(nullptr);
    std::_Exit(status);
  }
  reportAndExit(("cannot load the prtlight CLI library next to " + folder +
                 (errors.empty() ? std::string(": not found") : ":" + errors))
                    .c_str());
}
