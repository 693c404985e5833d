#pragma once
// Fixtures shared by the tests and the bench reports: scratch files, simple geometry, volumes with
// distinct values everywhere, and small numeric helpers. Not installed.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <prtlight/scene/scene.hpp>
#include <prtlight/sh/coeffs.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight::testing {

namespace fs = std::filesystem;

// This process's own scratch folder under the system's temporary directory: fresh at the first
// call, removed with everything in it at exit.
const fs::path& scratchFolder();

// A file name in scratchFolder().
fs::path scratch(const std::string& name);

// A box of six quads; normals point inwards when `inward` (a room), outwards otherwise (a solid).
Mesh box(const glm::vec3& lo, const glm::vec3& hi, bool inward);

// The room with a skylight of the transport tests and reports: a closed 2 x 2 x 2 room (x, z in
// [-1, 1], y in [0, 2], walls albedo 0.7, facing inwards) with a square opening [-h, h]^2 in the
// ceiling, a block (albedo 0.6, 0.5, 0.4) on the floor, a constant sky of radiance 3 (SH order 1)
// and a small spherical light (r 0.08, radiance 40) inside; the camera looks at the block.
Scene roomWithSkylight(float h = 0.3f);

// The L2 norm of every coefficient of every channel.
double energy(const ShRgb& c);

// A volume with every coefficient, gradient and validity bit set from a fixed random stream, some
// probes invalid: lookups then mix all 8 neighbours with distinct values.
RadianceVolume noisyVolume(glm::ivec3 dims, int order);

// A 10 x 10 floor quad (facing +y) under the lowest point of `mesh`: the bunny-on-a-floor scene
// of the shadowed-relighting tests and reports.
Mesh floorBelow(const Mesh& mesh);

// sqrt(sum |got - truth|^2 / sum |truth|^2) over per-vertex colours.
double relativeRms(const std::vector<glm::vec3>& got, const std::vector<glm::vec3>& truth);

// The radiance SH at q of a sphere (centre c, radius r, uniform radiance) by Monte Carlo of the
// defining integral with ray-sphere visibility: a truth that shares no code with sphereLight().
ShRgb sphereLightMonteCarlo(const glm::dvec3& c, double r, double radiance, const glm::dvec3& q,
                            int order, int samples, unsigned seed);

// An environment variable read as a count (PRTLIGHT_CONCURRENT_LOOKUPS and the like), or fallback.
std::size_t countEnv(const char* name, std::size_t fallback);

} // namespace prtlight::testing
