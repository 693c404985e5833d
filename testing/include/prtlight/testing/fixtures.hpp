#pragma once
// Fixtures shared by the tests and the bench reports: scratch files, simple geometry, volumes with
// distinct values everywhere, and small numeric helpers. Not installed.
#include <cstddef>
#include <filesystem>
#include <string>

#include <glm/vec3.hpp>

#include <prtlight/scene/scene.hpp>
#include <prtlight/sh/coeffs.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight::testing {

namespace fs = std::filesystem;

// A file name in a per-process scratch folder under the system's temporary directory.
fs::path scratch(const std::string& name);

// A box of six quads; normals point inwards when `inward` (a room), outwards otherwise (a solid).
Mesh box(const glm::vec3& lo, const glm::vec3& hi, bool inward);

// The L2 norm of every coefficient of every channel.
double energy(const ShRgb& c);

// A volume with every coefficient, gradient and validity bit set from a fixed random stream, some
// probes invalid: lookups then mix all 8 neighbours with distinct values.
RadianceVolume noisyVolume(glm::ivec3 dims, int order);

// An environment variable read as a count (PRTLIGHT_CONCURRENT_LOOKUPS and the like), or fallback.
std::size_t countEnv(const char* name, std::size_t fallback);

} // namespace prtlight::testing
