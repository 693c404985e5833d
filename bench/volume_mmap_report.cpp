// The memory-mapping figure of docs/reliability.md: writes a dims^3 order-3 RGB volume (256^3 by
// default, 1.8 GB without gradients), maps it with io::MappedVolume and reports the mapping's
// resident memory after opening and after batches of random lookups, with the lookup rate.
// Usage: prtlight_volume_mmap_report [PATH] [DIMS]; the file is removed at the end.
#include <prtlight/io/volume_file.hpp>
#include <prtlight/volume/volume.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

using namespace prtlight;

namespace {

double mib(std::size_t bytes) {
  return double(bytes) / double(1 << 20);
}

std::size_t processRss() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "/tmp/prtlight-mmap-report.vol";
  const int dims = argc > 2 ? std::stoi(argv[2]) : 256;
  {
    VolumeGrid g;
    g.boundsMin = {0, 0, 0};
    g.boundsMax = {1, 1, 1};
    g.dims = {dims, dims, dims};
    g.order = 3;
    RadianceVolume v(g, false);
    for (std::size_t i = 0; i < v.coeffs.size(); ++i) v.coeffs[i] = float(i % 977) * 1e-3f;
    const auto t0 = std::chrono::steady_clock::now();
    io::writeVolume(path, v);
    std::printf("wrote %s: %d^3 probes, order 3, %.0f MiB in %.1f s\n", path.c_str(), dims,
                mib(std::filesystem::file_size(path)),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("process RSS before mapping: %.1f MiB\n", mib(processRss()));
  const auto t0 = std::chrono::steady_clock::now();
  io::MappedVolume mapped(path);
  std::printf("open + checksum: %.2f s; mapping resident %.1f MiB, process RSS %.1f MiB\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              mib(mapped.residentBytes()), mib(processRss()));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  float out[27];
  double check = 0;
  std::size_t done = 0;
  // First queries inside a small box (a scene region that objects move in), then anywhere.
  auto batch = [&](const char* what, std::size_t count, double lo, double extent) {
    const auto t = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < count; ++i) {
      lookup(mapped.view(), {lo + extent * u(rng), lo + extent * u(rng), lo + extent * u(rng)},
             LookupMode::Trilinear, out);
      check += out[0];
    }
    done += count;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    std::printf("after %zu lookups (%s): mapping resident %.1f MiB (%.2f %% of the file), "
                "%.0f ns per lookup in this batch\n",
                done, what, mib(mapped.residentBytes()),
                100.0 * double(mapped.residentBytes()) / double(mapped.info().fileBytes),
                1e9 * s / double(count));
  };
  batch("10^6 in a box of 0.05^3 of the volume", 1000000, 0.4, 0.05);
  batch("10^6 more in the same box", 1000000, 0.4, 0.05);
  batch("10^4 anywhere", 10000, 0.0, 1.0);
  batch("10^6 more anywhere", 1000000, 0.0, 1.0);
  std::printf("(checksum of results %.3f)\n", check);
  std::filesystem::remove(path);
}
