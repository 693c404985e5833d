#include <prtlight/core/error.hpp>
#include <prtlight/io/volume_file.hpp>
#include <prtlight/volume/transfer_volume.hpp>
#include <prtlight/volume/volume.hpp>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include <prtlight/testing/fixtures.hpp>
#include <prtlight/testing/quadrature.hpp>
#include <prtlight/testing/tolerance.hpp>

using namespace prtlight;
using namespace prtlight::testing;

TEST(VolumeFile, MappedLookupsMatchInMemoryAndStayPartlyResident) {
  const RadianceVolume v = noisyVolume({40, 30, 20}, 3);
  const std::string path = scratch("mapped.vol").string();
  io::writeVolume(path, v);
  io::MappedVolume mapped(path);
  ASSERT_EQ(mapped.info().grid.dims, v.grid.dims);
  const std::size_t afterOpen = mapped.residentBytes();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-2.5, 2.5), y(-1.5, 1.5), z(-0.5, 3.5);
  std::vector<float> a(27), b(27);
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 q(x(rng), y(rng), z(rng));
    for (LookupMode mode : {LookupMode::Trilinear, LookupMode::Gradient}) {
      lookup(v, q, mode, a.data());
      lookup(mapped.view(), q, mode, b.data());
      ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * 4), 0);
    }
  }
  // The checksum pass reads every page, and open() drops them again.
  EXPECT_LT(afterOpen, mapped.info().fileBytes / 4) << afterOpen;
  EXPECT_GT(mapped.residentBytes(), 0u);
  const std::string shard = scratch("shard.vol").string();
  io::writeVolume(shard, v, 0, 100, 0, 2);
  EXPECT_THROW(io::MappedVolume{shard}, Error);
  fs::remove(path);
  fs::remove(shard);
}

// 10^8 lookups (PRTLIGHT_CONCURRENT_LOOKUPS; the sanitizer builds use fewer) from every thread,
// half from memory and half from a mapped file, each compared bit for bit with a one-thread
// reference of the same query.
TEST(VolumeLookup, ConcurrentLookupsAreBitStable) {
  const RadianceVolume v = noisyVolume({9, 7, 8}, 3);
  const std::string path = scratch("concurrent.vol").string();
  io::writeVolume(path, v);
  const io::MappedVolume mapped(path);
  constexpr std::size_t kQueries = 4096, kFloats = 27;
  std::vector<glm::dvec3> queries(kQueries);
  std::vector<float> reference(kQueries * 2 * kFloats);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-2.2, 2.2), y(-1.2, 1.2), z(-0.2, 3.2);
  for (std::size_t i = 0; i < kQueries; ++i) {
    queries[i] = {x(rng), y(rng), z(rng)};
    lookup(v, queries[i], LookupMode::Trilinear, &reference[(2 * i) * kFloats]);
    lookup(v, queries[i], LookupMode::Gradient, &reference[(2 * i + 1) * kFloats]);
  }
  const std::size_t total = countEnv("PRTLIGHT_CONCURRENT_LOOKUPS", 100'000'000);
  // Plain threads, more than the cores, so that lookups interleave (and TSan sees every edge).
  constexpr unsigned kThreads = 8;
  std::atomic<std::size_t> mismatches{0}, done{0};
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      float out[kFloats];
      std::size_t bad = 0, count = 0;
      for (std::size_t n = t; n < total; n += kThreads, ++count) {
        const std::size_t i = (n * 2654435761u) % kQueries, m = n & 1;
        const VolumeView& view = (n >> 1) & 1 ? mapped.view() : v.view();
        lookup(view, queries[i], m ? LookupMode::Gradient : LookupMode::Trilinear, out);
        bad += std::memcmp(out, &reference[(2 * i + m) * kFloats], sizeof out) != 0;
      }
      mismatches += bad;
      done += count;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(done.load(), total);
  EXPECT_EQ(mismatches.load(), 0u);
  fs::remove(path);
}

// Transfer volumes in the volume file format: bytes back as written, the checksum and the header
// checked, and no reader takes a transfer volume for a radiance volume or the other way round.
TEST(VolumeFile, TransferVolumesRoundTripAndAreNeverTakenForRadiance) {
  TransferVolume t;
  t.grid.dims = {3, 2, 2};
  t.grid.order = 2;
  t.skyOrder = 3;
  t.hasGradients = true;
  t.bake.faceSize = 8;
  t.bake.sceneHash = 0x1234;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  t.constant.resize(t.grid.probeCount() * t.rowsPerProbe());
  for (float& f : t.constant) f = u(rng);
  t.transfer.resize(t.constant.size() * t.skyCoeffs());
  for (float& f : t.transfer) f = u(rng);
  t.depth.resize(t.grid.probeCount() * 12);
  for (float& f : t.depth) f = u(rng) + 2.0f;
  t.valid = {1, 0, 1, 1, 1, 0, 1, 1, 1, 1, 0, 1};
  const std::string path = scratch("transfer.vol").string();
  io::writeTransferVolume(path, t);
  io::VolumeFileInfo info;
  const TransferVolume back = io::readTransferVolume(path, &info);
  EXPECT_EQ(info.skyOrder, 3);
  EXPECT_EQ(io::inspectVolume(path).skyOrder, 3);
  EXPECT_EQ(back.constant, t.constant);
  EXPECT_EQ(back.transfer, t.transfer);
  EXPECT_EQ(back.depth, t.depth);
  EXPECT_EQ(back.valid, t.valid);
  EXPECT_EQ(back.bake, t.bake);
  EXPECT_TRUE(back.hasGradients);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { io::readVolume(path); }).find("is a transfer volume"), std::string::npos);
  EXPECT_NE(message([&] { io::MappedVolume m(path); }).find("relight"), std::string::npos);
  EXPECT_NE(message([&] { io::mergeShards({path}); }).find("transfer volume"), std::string::npos);
  const std::string radiance = scratch("radiance.vol").string();
  io::writeVolume(radiance, noisyVolume({2, 2, 2}, 2));
  EXPECT_NE(message([&] { io::readTransferVolume(radiance); }).find("is a radiance volume"),
            std::string::npos);
  // One flipped byte anywhere is caught.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string corrupt = scratch("transfer-corrupt.vol").string();
  for (std::size_t at : {std::size_t(300), bytes.size() / 2, bytes.size() - 20}) {
    std::string c = bytes;
    c[at] ^= 0x10;
    std::ofstream(corrupt, std::ios::binary) << c;
    EXPECT_THROW(io::readTransferVolume(corrupt), Error) << at;
  }
  // Nothing non-finite is written, and the file already there is kept.
  TransferVolume bad = t;
  bad.transfer[7] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(io::writeTransferVolume(path, bad), Error);
  EXPECT_EQ(io::readTransferVolume(path).transfer, t.transfer);
}
