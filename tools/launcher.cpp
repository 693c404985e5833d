// `prtlight` itself: a small launcher that loads the CLI (cli_main.cpp) with dlopen: the light
// library (libprtlight_cli_light.so: no image codecs, GL or Embree, so it starts in milliseconds)
// for the commands that need none of them and for the top-level help, the full one
// (libprtlight_cli.so) for the rest (command_table.hpp). The CLI's libraries (OpenImageIO and what
// it pulls in) start threads in their static constructors; linked into the executable, a failure
// there (low memory, `ulimit -v`) ended the process before main with an uncaught std::system_error.
// Loaded here, after the terminate handler is installed, any such failure, and any exception that
// escapes a thread, is one "prtlight: error:" line and exit status 1.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "command_table.hpp"

#include <dlfcn.h>
#include <limits.h>
#include <unistd.h>

namespace {

[[noreturn]] void reportAndExit(const char* what) {
  std::fprintf(stderr, "prtlight: error: %s\n", what);
  std::fflush(stderr);
  std::_Exit(1);
}

[[noreturn]] void onTerminate() {
  std::string what = "the process could not continue (out of memory or threads?)";
  if (std::current_exception()) {
    try {
      throw;
    } catch (const std::exception& x) {
      what = std::string(x.what()) + " (out of memory or threads?)";
    } catch (...) {
    }
  }
  reportAndExit(what.c_str());
}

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
    void* library = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library) {
      errors += std::string(" ") + ::dlerror();
      continue;
    }
    using CliMain = int (*)(int, char**);
    auto cliMain = reinterpret_cast<CliMain>(::dlsym(library, "prtlight_cli_main"));
    if (!cliMain) reportAndExit(("\"" + candidate + "\" has no prtlight_cli_main").c_str());
    const int status = cliMain(argc, argv);
    std::fflush(stdout);
    // Leave without unloading: the libraries' own exit-time clean-up is not needed and may start
    // threads again.
    std::exit(status);
  }
  reportAndExit(("cannot load the prtlight CLI library next to " + folder +
                 (errors.empty() ? std::string(": not found") : ":" + errors))
                    .c_str());
}
