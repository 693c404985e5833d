#pragma once
// Volume files (docs/volume.md): a 128-byte little-endian header (magic "PRTLVOL1", version,
// dims, bounds, order, coefficient type, flags, the probe range a shard covers), from version 2
// a 128-byte bake record (face size, rays per texel, bounces, samples, gradient source, scene
// hash: BakeRecord), the float32
// coefficients, gradients and validity of that range, then an FNV-1a 64-bit checksum of all that
// precedes it. Arrays are 4-byte aligned after the header, so the file can be memory-mapped.
// Files are written atomically (temporary file, then rename).
#include <cstdint>
#include <string>
#include <vector>

#include <prtlight/volume/transfer_volume.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight::io {

struct VolumeFileInfo {
  std::uint32_t version = 0;
  VolumeGrid grid;
  bool hasGradients = false, hasValidity = false, hasDepth = false;
  std::uint64_t probeBegin = 0, probeEnd = 0; // the range this file holds
  std::uint32_t shardIndex = 0, shardCount = 1;
  std::uint64_t fileBytes = 0;
  BakeRecord bake;  // version 2; zero in version 1 files
  int skyOrder = 0; // a transfer volume's sky order; 0: a radiance volume
};

// Writes probes [probeBegin, probeEnd) of `volume` (all of them by default) as shard
// shardIndex/shardCount. Gradients are written when the volume has them.
void writeVolume(const std::string& path, const RadianceVolume& volume,
                 std::uint64_t probeBegin = 0, std::uint64_t probeEnd = UINT64_MAX,
                 std::uint32_t shardIndex = 0, std::uint32_t shardCount = 1);

// Reads and validates a file (size, header, checksum) through a read-only memory map; throws
// Error naming what is wrong (truncated, corrupt, wrong magic or version, ...). The probes outside
// a shard's range are left zero and invalid.
RadianceVolume readVolume(const std::string& path, VolumeFileInfo* info = nullptr);
VolumeFileInfo inspectVolume(const std::string& path); // validates too

// A whole (unsharded) volume file memory-mapped read-only, for lookups straight from the file:
// only the pages that lookups touch become resident, so volumes far larger than RAM work.
// open() validates the header and the checksum (which reads the file once), then tells the
// kernel the pages are not needed, so the resident set starts small.
class MappedVolume {
public:
  MappedVolume() = default;
  explicit MappedVolume(const std::string& path) { open(path); }
  ~MappedVolume();
  MappedVolume(const MappedVolume&) = delete;
  MappedVolume& operator=(const MappedVolume&) = delete;

  void open(const std::string& path); // throws Error as readVolume does, and for shard files
  const VolumeView& view() const { return view_; }
  const VolumeFileInfo& info() const { return info_; }
  // Bytes of the mapping resident in this process now (mincore).
  std::size_t residentBytes() const;

private:
  void close();
  void* data_ = nullptr;
  std::size_t size_ = 0;
  VolumeView view_;
  VolumeFileInfo info_;
};

// Transfer volumes (transfer_volume.hpp) in the same format: header coefficient type 1, the sky
// order in the bake record, the constant and transfer rows in place of coefficients and
// gradients, probes [probeBegin, probeEnd) as shard shardIndex/shardCount (reading leaves the
// others zero and invalid). readVolume, MappedVolume and mergeShards refuse them with a message
// that says to relight first, and readTransferVolume refuses radiance volumes.
// mergeTransferShards joins transfer shards as mergeShards does radiance ones (same grid, sky
// order and bake record, exact tiling); their gradients are per probe, so nothing is recomputed
// and the merged volume is the one-piece bake.
void writeTransferVolume(const std::string& path, const TransferVolume& transfer,
                         std::uint64_t probeBegin = 0, std::uint64_t probeEnd = UINT64_MAX,
                         std::uint32_t shardIndex = 0, std::uint32_t shardCount = 1);
TransferVolume readTransferVolume(const std::string& path, VolumeFileInfo* info = nullptr);
TransferVolume mergeTransferShards(const std::vector<std::string>& paths);

// Joins shard files that tile the grid's probes exactly (same grid, order and flags). When every
// shard carries gradients (analytic bakes) they are kept; otherwise they are computed from
// neighbouring probes, exactly as a one-piece bake does. Either way the merged file has the same
// bytes as a one-piece bake.
RadianceVolume mergeShards(const std::vector<std::string>& paths);

} // namespace prtlight::io
