#include <prtlight/io/volume_file.hpp>

#include <prtlight/io/coeffs_json.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/sh/sh.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace prtlight::io {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'P', 'R', 'T', 'L', 'V', 'O', 'L', '1'};
// Version 1: the 128-byte header. Version 2 (written now): the same header, then a 128-byte bake
// record (BakeRecord), so the arrays start at byte 256.
constexpr std::uint32_t kVersion = 2;
constexpr std::size_t kHeaderBytesV1 = 128, kHeaderBytes = 256;
constexpr std::uint32_t kFlagGradients = 1, kFlagValidity = 2, kFlagDepth = 4;
// Header::coeffType: 0, a radiance volume; 1, a transfer volume (transfer_volume.hpp), whose sky
// order is in the bake record. Builds before transfer volumes refuse type 1 ("unsupported
// layout"), so no older reader takes a transfer for radiance.
constexpr std::uint32_t kRadiance = 0, kTransfer = 1;

#pragma pack(push, 1)
struct Header {
  char magic[8];
  std::uint32_t version, headerBytes;
  std::int32_t dims[3];
  std::uint32_t order;
  double boundsMin[3], boundsMax[3];
  std::uint32_t coeffType, flags;
  std::uint64_t probeBegin, probeEnd;
  std::uint32_t shardIndex, shardCount;
  std::uint64_t payloadBytes, reserved;
};
struct BakeHeader {
  std::uint32_t faceSize, raysPerTexel, bounces, lightSamples, bounceSkySamples, bounceLightSamples,
      gradients, gradientLimiter;
  std::uint64_t sceneHash;
  std::uint32_t skyOrder; // transfer volumes; 0 in radiance volumes
  std::uint32_t content;  // VolumeContent; 0 (everything) in files written before it
  std::uint32_t perPixelLights;
  unsigned char reserved[76];
};
#pragma pack(pop)
static_assert(sizeof(Header) == kHeaderBytesV1);
static_assert(sizeof(Header) + sizeof(BakeHeader) == kHeaderBytes);

std::uint64_t fnv1a(const unsigned char* data, std::size_t n,
                    std::uint64_t h = 1469598103934665603ull) {
  for (std::size_t i = 0; i < n; ++i) h = (h ^ data[i]) * 1099511628211ull;
  return h;
}

// Order of the arrays: coefficients, gradients (flag 1), depth moments (flag 4, 12 floats per
// probe), validity (padded to 8 bytes). A transfer volume has, in place of the first two, its
// constant rows [probe][row] and transfer rows [probe][sky coeff][row] (TransferVolume's arrays).
// Either way the leading floats number probes * rows * (1 + sky coefficients).
std::size_t leadingFloats(std::uint64_t probes, std::size_t n, bool gradients,
                          std::size_t skyCoeffs) {
  return probes * n * (gradients ? 12 : 3) * (1 + skyCoeffs);
}
std::size_t payloadBytes(std::uint64_t probes, std::size_t n, bool gradients, bool depth,
                         std::size_t skyCoeffs = 0) {
  const std::size_t validity = (probes + 7) / 8 * 8;
  return leadingFloats(probes, n, gradients, skyCoeffs) * 4 + (depth ? probes * 12 * 4 : 0) +
         validity;
}

struct Mapping {
  void* data = MAP_FAILED;
  std::size_t size = 0;
  ~Mapping() {
    if (data != MAP_FAILED) munmap(data, size);
  }
};

// Maps, validates and returns the header; `bytes` points at the mapping.
Header openValidated(const std::string& path, Mapping& m, VolumeFileInfo& info) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw Error("cannot open volume \"" + path + "\": " + std::strerror(errno));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error("cannot open volume \"" + path +
                "\": " + (S_ISDIR(st.st_mode) ? "it is a folder" : "not a regular file"));
  }
  m.size = std::size_t(st.st_size);
  if (m.size < kHeaderBytesV1 + 8) {
    ::close(fd);
    throw Error("volume \"" + path + "\" is truncated (" + std::to_string(m.size) + " bytes)");
  }
  m.data = mmap(nullptr, m.size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (m.data == MAP_FAILED) throw Error("cannot map volume \"" + path + "\"");
  const auto* bytes = static_cast<const unsigned char*>(m.data);
  Header h;
  std::memcpy(&h, bytes, sizeof h);
  if (std::memcmp(h.magic, kMagic, 8) != 0)
    throw Error("\"" + path + "\" is not a prtlight volume (bad magic)");
  if (h.version != 1 && h.version != kVersion)
    throw Error("volume \"" + path + "\" has version " + std::to_string(h.version) +
                "; this build reads 1 and 2");
  if (h.headerBytes != (h.version == 1 ? kHeaderBytesV1 : kHeaderBytes) ||
      (h.coeffType != kRadiance && (h.coeffType != kTransfer || h.version < 2)) ||
      m.size < h.headerBytes + 8)
    throw Error("volume \"" + path + "\" has an unsupported layout");
  info.version = h.version;
  if (h.version >= 2) {
    BakeHeader b;
    std::memcpy(&b, bytes + sizeof h, sizeof b);
    if (b.gradients > 3 || b.gradientLimiter > 1 || b.content > 2)
      throw Error("volume \"" + path + "\" has a bad bake record");
    info.bake = {b.faceSize,
                 b.raysPerTexel,
                 b.bounces,
                 b.lightSamples,
                 b.bounceSkySamples,
                 b.bounceLightSamples,
                 GradientSource(b.gradients),
                 b.gradientLimiter,
                 b.sceneHash,
                 VolumeContent(b.content),
                 b.perPixelLights};
    info.skyOrder = h.coeffType == kTransfer ? int(b.skyOrder) : 0;
    if (h.coeffType == kTransfer && (b.skyOrder < 1 || b.skyOrder > std::uint32_t(kMaxOrder)))
      throw Error("volume \"" + path + "\" has a bad bake record (sky order " +
                  std::to_string(b.skyOrder) + ")");
  }
  info.grid.dims = {h.dims[0], h.dims[1], h.dims[2]};
  info.grid.order = int(h.order);
  info.grid.boundsMin = {h.boundsMin[0], h.boundsMin[1], h.boundsMin[2]};
  info.grid.boundsMax = {h.boundsMax[0], h.boundsMax[1], h.boundsMax[2]};
  try {
    checkGrid(info.grid);
  } catch (const Error& e) {
    throw Error("volume \"" + path + "\" has a bad header: " + e.what());
  }
  info.hasGradients = h.flags & kFlagGradients;
  info.hasValidity = h.flags & kFlagValidity;
  info.hasDepth = h.flags & kFlagDepth;
  info.probeBegin = h.probeBegin;
  info.probeEnd = h.probeEnd;
  info.shardIndex = h.shardIndex;
  info.shardCount = h.shardCount;
  info.fileBytes = m.size;
  if (h.probeBegin > h.probeEnd || h.probeEnd > info.grid.probeCount() || h.shardCount == 0 ||
      h.shardIndex >= h.shardCount)
    throw Error("volume \"" + path + "\" has a bad probe range");
  const std::size_t skyCoeffs = std::size_t(info.skyOrder) * info.skyOrder;
  const std::size_t expect = payloadBytes(h.probeEnd - h.probeBegin, std::size_t(h.order) * h.order,
                                          info.hasGradients, info.hasDepth, skyCoeffs);
  if (h.payloadBytes != expect)
    throw Error("volume \"" + path + "\" has a bad header: it records a payload of " +
                std::to_string(h.payloadBytes) + " bytes where its grid needs " +
                std::to_string(expect));
  if (m.size != h.headerBytes + expect + 8)
    throw Error("volume \"" + path + "\" is truncated or has extra bytes (" +
                std::to_string(m.size) + " bytes, expected " +
                std::to_string(h.headerBytes + expect + 8) + ")");
  std::uint64_t stored;
  std::memcpy(&stored, bytes + m.size - 8, 8);
  if (fnv1a(bytes, m.size - 8) != stored)
    throw Error("volume \"" + path + "\" is corrupt (checksum mismatch)");
  // writeVolume refuses inf and NaN, so a file that holds them was not written by prtlight: refuse
  // it here, not at every lookup.
  const std::size_t probes = h.probeEnd - h.probeBegin, n = std::size_t(h.order) * h.order;
  const std::size_t floats =
      leadingFloats(probes, n, info.hasGradients, skyCoeffs) + (info.hasDepth ? probes * 12 : 0);
  for (std::size_t i = 0; i < floats; ++i) {
    float f;
    std::memcpy(&f, bytes + h.headerBytes + 4 * i, 4);
    if (!std::isfinite(f))
      throw Error("volume \"" + path + "\" holds a non-finite value (float " + std::to_string(i) +
                  " of its payload)");
  }
  return h;
}

void refuseTransfer(const std::string& path, const VolumeFileInfo& info) {
  if (info.skyOrder > 0)
    throw Error("\"" + path +
                "\" is a transfer volume, not radiance: relight it under a sky first (prtlight "
                "relight)");
}

// The bake record as stored.
BakeHeader bakeHeaderOf(const BakeRecord& r, std::uint32_t skyOrder) {
  BakeHeader b{};
  b.faceSize = r.faceSize;
  b.raysPerTexel = r.raysPerTexel;
  b.bounces = r.bounces;
  b.lightSamples = r.lightSamples;
  b.bounceSkySamples = r.bounceSkySamples;
  b.bounceLightSamples = r.bounceLightSamples;
  b.gradients = std::uint32_t(r.gradients);
  b.gradientLimiter = r.gradientLimiter;
  b.sceneHash = r.sceneHash;
  b.skyOrder = skyOrder;
  b.content = std::uint32_t(r.content);
  b.perPixelLights = r.perPixelLights;
  return b;
}

Header headerOf(const VolumeGrid& grid) {
  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kVersion;
  h.headerBytes = kHeaderBytes;
  for (int a = 0; a < 3; ++a) {
    h.dims[a] = grid.dims[a];
    h.boundsMin[a] = grid.boundsMin[a];
    h.boundsMax[a] = grid.boundsMax[a];
  }
  h.order = std::uint32_t(grid.order);
  return h;
}

} // namespace

void writeVolume(const std::string& path, const RadianceVolume& v, std::uint64_t begin,
                 std::uint64_t end, std::uint32_t shardIndex, std::uint32_t shardCount) {
  const std::uint64_t count = v.grid.probeCount();
  end = std::min<std::uint64_t>(end, count);
  if (begin > end || shardCount == 0 || shardIndex >= shardCount)
    throw Error("bad probe range for a volume file");
  const std::size_t n = v.coeffsPerProbe(), probes = end - begin;
  const bool grads = !v.gradients.empty();
  // A volume of inf or NaN would pass its checksum and fail every later lookup: refuse it here.
  auto refuseNonFinite = [&](const std::vector<float>& values, std::size_t perProbe,
                             const char* what) {
    for (std::size_t i = begin * perProbe; i < end * perProbe && i < values.size(); ++i)
      if (!std::isfinite(values[i])) {
        const glm::dvec3 at = v.grid.probePosition(i / perProbe);
        char where[96];
        std::snprintf(where, sizeof where, " at (%.9g, %.9g, %.9g)", at.x, at.y, at.z);
        throw Error("cannot write \"" + path + "\": probe " + std::to_string(i / perProbe) + where +
                    " has non-finite " + what +
                    " (the scene's light values overflow float?); nothing was written");
      }
  };
  refuseNonFinite(v.coeffs, n * 3, "coefficients");
  if (grads) refuseNonFinite(v.gradients, n * 9, "gradients");
  Header h = headerOf(v.grid);
  const bool depth = !v.depth.empty();
  h.flags = (grads ? kFlagGradients : 0) | kFlagValidity | (depth ? kFlagDepth : 0);
  h.probeBegin = begin;
  h.probeEnd = end;
  h.shardIndex = shardIndex;
  h.shardCount = shardCount;
  h.payloadBytes = payloadBytes(probes, n, grads, depth);
  std::vector<unsigned char> buf(kHeaderBytes + h.payloadBytes + 8, 0);
  std::memcpy(buf.data(), &h, sizeof h);
  const BakeHeader b = bakeHeaderOf(v.bake, 0);
  std::memcpy(buf.data() + sizeof h, &b, sizeof b);
  unsigned char* p = buf.data() + kHeaderBytes;
  std::memcpy(p, v.coeffs.data() + begin * n * 3, probes * n * 3 * 4);
  p += probes * n * 3 * 4;
  if (grads) {
    std::memcpy(p, v.gradients.data() + begin * n * 9, probes * n * 9 * 4);
    p += probes * n * 9 * 4;
  }
  if (depth) {
    std::memcpy(p, v.depth.data() + begin * 12, probes * 12 * 4);
    p += probes * 12 * 4;
  }
  std::memcpy(p, v.valid.data() + begin, probes);
  const std::uint64_t sum = fnv1a(buf.data(), buf.size() - 8);
  std::memcpy(buf.data() + buf.size() - 8, &sum, 8);
  saveBytes(path, buf.data(), buf.size());
}

RadianceVolume readVolume(const std::string& path, VolumeFileInfo* infoOut) {
  Mapping m;
  VolumeFileInfo info;
  const Header h = openValidated(path, m, info);
  refuseTransfer(path, info);
  RadianceVolume v(info.grid, info.hasGradients);
  v.bake = info.bake;
  std::fill(v.valid.begin(), v.valid.end(), 0);
  const std::size_t n = v.coeffsPerProbe(), probes = h.probeEnd - h.probeBegin;
  const unsigned char* p = static_cast<const unsigned char*>(m.data) + h.headerBytes;
  std::memcpy(v.coeffs.data() + h.probeBegin * n * 3, p, probes * n * 3 * 4);
  p += probes * n * 3 * 4;
  if (info.hasGradients) {
    std::memcpy(v.gradients.data() + h.probeBegin * n * 9, p, probes * n * 9 * 4);
    p += probes * n * 9 * 4;
  }
  if (info.hasDepth) {
    v.depth.assign(v.grid.probeCount() * 12, 0.0f);
    std::memcpy(v.depth.data() + h.probeBegin * 12, p, probes * 12 * 4);
    p += probes * 12 * 4;
  }
  std::memcpy(v.valid.data() + h.probeBegin, p, probes);
  if (infoOut) *infoOut = info;
  return v;
}

MappedVolume::~MappedVolume() {
  close();
}

void MappedVolume::close() {
  if (data_) munmap(data_, size_);
  data_ = nullptr;
  size_ = 0;
  view_ = {};
}

void MappedVolume::open(const std::string& path) {
  Mapping m;
  VolumeFileInfo info;
  const Header h = openValidated(path, m, info);
  refuseTransfer(path, info);
  if (h.probeBegin != 0 || h.probeEnd != info.grid.probeCount())
    throw Error("volume \"" + path + "\" is shard " + std::to_string(h.shardIndex) + "/" +
                std::to_string(h.shardCount) + "; merge the shards before mapping it");
  close();
  data_ = m.data;
  size_ = m.size;
  m.data = MAP_FAILED;                  // ownership moves here
  madvise(data_, size_, MADV_DONTNEED); // clean file pages: dropped now, re-read on demand
  madvise(data_, size_, MADV_RANDOM);   // lookups jump around: no read-ahead or fault-around
  const std::size_t n = std::size_t(h.order) * h.order, probes = h.probeEnd;
  const auto* p = static_cast<const unsigned char*>(data_) + h.headerBytes;
  view_.grid = info.grid;
  view_.coeffs = reinterpret_cast<const float*>(p);
  p += probes * n * 3 * 4;
  view_.gradients = nullptr;
  if (info.hasGradients) {
    view_.gradients = reinterpret_cast<const float*>(p);
    p += probes * n * 9 * 4;
  }
  view_.depth = nullptr;
  if (info.hasDepth) {
    view_.depth = reinterpret_cast<const float*>(p);
    p += probes * 12 * 4;
  }
  view_.valid = p;
  info_ = info;
}

std::size_t MappedVolume::residentBytes() const {
  // The mapping's own "Rss:" in /proc/self/smaps; mincore() would report the page cache instead.
  if (!data_) return 0;
  std::ifstream smaps("/proc/self/smaps");
  const auto start = reinterpret_cast<std::uintptr_t>(data_);
  std::string line;
  bool inMapping = false;
  while (std::getline(smaps, line)) {
    const auto dash = line.find('-');
    if (dash != std::string::npos && dash > 0 &&
        std::isxdigit(static_cast<unsigned char>(line[0])) && line.find(' ') > dash) {
      inMapping = std::stoull(line.substr(0, dash), nullptr, 16) == start;
    } else if (inMapping && line.rfind("Rss:", 0) == 0) {
      return std::stoull(line.substr(4)) * 1024; // "Rss:  123 kB"
    }
  }
  return 0;
}

VolumeFileInfo inspectVolume(const std::string& path) {
  Mapping m;
  VolumeFileInfo info;
  openValidated(path, m, info);
  return info;
}

namespace {

// The shards' headers sorted by probe range, after checking that they are pieces of one volume of
// this kind (same grid; for transfer volumes the same sky order and flags; the same bake record)
// that tile its probes exactly.
std::vector<std::pair<VolumeFileInfo, std::string>>
tiledShards(const std::vector<std::string>& paths, bool transfer) {
  if (paths.empty()) throw Error("merge needs at least one shard");
  std::vector<std::pair<VolumeFileInfo, std::string>> shards;
  for (const auto& p : paths) {
    shards.push_back({inspectVolume(p), p});
    if (!transfer)
      refuseTransfer(p, shards.back().first);
    else if (shards.back().first.skyOrder == 0)
      throw Error("shard \"" + p + "\" is a radiance volume; the others are transfer volumes");
  }
  const VolumeFileInfo& first = shards[0].first;
  for (const auto& [info, p] : shards) {
    const bool sameGrid =
        info.grid.dims == first.grid.dims && info.grid.order == first.grid.order &&
        info.grid.boundsMin == first.grid.boundsMin && info.grid.boundsMax == first.grid.boundsMax;
    const bool sameLayout =
        !transfer || (info.skyOrder == first.skyOrder && info.hasGradients == first.hasGradients &&
                      info.hasDepth == first.hasDepth);
    if (!sameGrid || !sameLayout)
      throw Error("shard \"" + p + "\" belongs to a different volume than \"" + shards[0].second +
                  "\"");
  }
  for (const auto& [info, p] : shards)
    if (!(info.bake == first.bake))
      throw Error("shard \"" + p +
                  "\" was baked from another scene or with other settings than \"" +
                  shards[0].second + "\" (its bake record differs)");
  std::sort(shards.begin(), shards.end(),
            [](const auto& a, const auto& b) { return a.first.probeBegin < b.first.probeBegin; });
  std::uint64_t next = 0;
  for (const auto& [info, p] : shards) {
    if (info.probeBegin != next)
      throw Error(info.probeBegin < next ? "shard \"" + p + "\" overlaps another"
                                         : "shards leave probes " + std::to_string(next) + ".." +
                                               std::to_string(info.probeBegin) + " missing");
    next = info.probeEnd;
  }
  if (next != first.grid.probeCount())
    throw Error("shards leave probes " + std::to_string(next) + " and up missing");
  return shards;
}

} // namespace

RadianceVolume mergeShards(const std::vector<std::string>& paths) {
  const auto shards = tiledShards(paths, false);
  const VolumeFileInfo& first = shards[0].first;
  RadianceVolume merged(first.grid, true);
  merged.bake = first.bake;
  bool allGradients = true, allDepth = true;
  for (const auto& [info, p] : shards) {
    allGradients = allGradients && info.hasGradients;
    allDepth = allDepth && info.hasDepth;
  }
  if (allDepth) merged.depth.assign(merged.grid.probeCount() * 12, 0.0f);
  for (const auto& [info, p] : shards) {
    const RadianceVolume part = readVolume(p);
    const std::size_t n = merged.coeffsPerProbe();
    if (allDepth)
      std::copy(part.depth.begin() + info.probeBegin * 12, part.depth.begin() + info.probeEnd * 12,
                merged.depth.begin() + info.probeBegin * 12);
    if (allGradients)
      std::copy(part.gradients.begin() + info.probeBegin * n * 9,
                part.gradients.begin() + info.probeEnd * n * 9,
                merged.gradients.begin() + info.probeBegin * n * 9);
    std::copy(part.coeffs.begin() + info.probeBegin * n * 3,
              part.coeffs.begin() + info.probeEnd * n * 3,
              merged.coeffs.begin() + info.probeBegin * n * 3);
    std::copy(part.valid.begin() + info.probeBegin, part.valid.begin() + info.probeEnd,
              merged.valid.begin() + info.probeBegin);
  }
  // Shards that carry their own gradients (analytic bakes) keep them; otherwise they come from
  // neighbouring probes, as a one-piece bake computes them.
  if (!allGradients) gradientsFromNeighbours(merged);
  // Limiting needs each probe's neighbours, so shards leave it to the merge.
  if (first.bake.gradientLimiter == 1) limitGradients(merged);
  return merged;
}

void writeTransferVolume(const std::string& path, const TransferVolume& t, std::uint64_t begin,
                         std::uint64_t end, std::uint32_t shardIndex, std::uint32_t shardCount) {
  try {
    checkTransferVolume(t);
  } catch (const Error& e) {
    throw Error("cannot write \"" + path + "\": " + e.what() + "; nothing was written");
  }
  const std::size_t all = t.grid.probeCount(), n = std::size_t(t.grid.order) * t.grid.order;
  end = std::min<std::uint64_t>(end, all);
  if (begin > end || shardCount == 0 || shardIndex >= shardCount)
    throw Error("bad probe range for a volume file");
  const std::size_t probes = end - begin, rows = t.rowsPerProbe(), skyN = t.skyCoeffs();
  const bool depth = !t.depth.empty();
  Header h = headerOf(t.grid);
  h.coeffType = kTransfer;
  h.flags = (t.hasGradients ? kFlagGradients : 0) | kFlagValidity | (depth ? kFlagDepth : 0);
  h.probeBegin = begin;
  h.probeEnd = end;
  h.shardIndex = shardIndex;
  h.shardCount = shardCount;
  h.payloadBytes = payloadBytes(probes, n, t.hasGradients, depth, skyN);
  std::vector<unsigned char> buf(kHeaderBytes + h.payloadBytes + 8, 0);
  std::memcpy(buf.data(), &h, sizeof h);
  const BakeHeader b = bakeHeaderOf(t.bake, std::uint32_t(t.skyOrder));
  std::memcpy(buf.data() + sizeof h, &b, sizeof b);
  unsigned char* p = buf.data() + kHeaderBytes;
  auto put = [&](const float* from, std::size_t floats) {
    std::memcpy(p, from, floats * 4);
    p += floats * 4;
  };
  put(t.constant.data() + begin * rows, probes * rows);
  put(t.transfer.data() + begin * skyN * rows, probes * skyN * rows);
  if (depth) put(t.depth.data() + begin * 12, probes * 12);
  std::memcpy(p, t.valid.data() + begin, probes);
  const std::uint64_t sum = fnv1a(buf.data(), buf.size() - 8);
  std::memcpy(buf.data() + buf.size() - 8, &sum, 8);
  saveBytes(path, buf.data(), buf.size());
}

TransferVolume readTransferVolume(const std::string& path, VolumeFileInfo* infoOut) {
  Mapping m;
  VolumeFileInfo info;
  const Header h = openValidated(path, m, info);
  if (info.skyOrder == 0)
    throw Error("\"" + path +
                "\" is a radiance volume, not a transfer volume (bake one with "
                "prtlight bake --transfer)");
  TransferVolume t;
  t.grid = info.grid;
  t.skyOrder = info.skyOrder;
  t.bake = info.bake;
  t.hasGradients = info.hasGradients;
  const std::size_t all = t.grid.probeCount(), rows = t.rowsPerProbe(), skyN = t.skyCoeffs();
  const std::size_t begin = h.probeBegin, probes = h.probeEnd - h.probeBegin;
  const unsigned char* p = static_cast<const unsigned char*>(m.data) + h.headerBytes;
  auto get = [&](float* to, std::size_t floats) {
    std::memcpy(to, p, floats * 4);
    p += floats * 4;
  };
  t.constant.assign(all * rows, 0.0f);
  get(t.constant.data() + begin * rows, probes * rows);
  t.transfer.assign(all * skyN * rows, 0.0f);
  get(t.transfer.data() + begin * skyN * rows, probes * skyN * rows);
  if (info.hasDepth) {
    t.depth.assign(all * 12, 0.0f);
    get(t.depth.data() + begin * 12, probes * 12);
  }
  t.valid.assign(all, 0);
  std::memcpy(t.valid.data() + begin, p, probes);
  if (infoOut) *infoOut = info;
  return t;
}

TransferVolume mergeTransferShards(const std::vector<std::string>& paths) {
  const auto shards = tiledShards(paths, true);
  TransferVolume merged;
  for (const auto& [info, p] : shards) {
    const TransferVolume part = readTransferVolume(p);
    if (merged.constant.empty()) {
      merged = part; // its own range, and the grid, record and sizes of all
      continue;
    }
    copyProbes(part, info.probeBegin, info.probeEnd, merged);
  }
  return merged;
}

} // namespace prtlight::io
