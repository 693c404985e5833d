// The demo's time of day. The room of the main job (its two lights kept) is baked once as a
// transfer volume from an order-8 sky; the sky map's sun is extracted as a light (extractSun: a
// disc and the residual map), and the whole sky turns through 24 steps of 15 degrees about the
// horizontal axis that carries the sun through the zenith. Each step is relit twice:
// - folded: the sun's order-8 SH added to the residual's, relit through the transfer; equal to a
//   re-bake under the same SH sky (float rounding);
// - sun extracted: the residual relit through the transfer, the sun's direct light with
//   visibility from shadow rays (bake::MovingLightProbes, the sun a sphere far away), and its
//   bounce light from the transfer's bounce part (the transfer less a direct-only transfer,
//   applied to the sun's order-8 SH); compared with a re-bake that has the sun as that sphere.
// The room is drawn through each relit volume (cpu_ref, per-pixel lookups) and scored against the
// reference renderer in full mode under the turned map itself.
#include "time_of_day.hpp"

#include <prtlight/bake/bake.hpp>
#include <prtlight/bake/moving_lights.hpp>
#include <prtlight/bake/transfer.hpp>
#include <prtlight/core/error.hpp>
#include <prtlight/cpu_ref/renderer.hpp>
#include <prtlight/io/image_io.hpp>
#include <prtlight/io/safe_write.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/lighting/lights.hpp>
#include <prtlight/lighting/sun.hpp>
#include <prtlight/reference/renderer.hpp>
#include <prtlight/sh/rotation.hpp>
#include <prtlight/volume/transfer_volume.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "demo_parts.hpp"

namespace prtlight::demo {

namespace {

// RMS of the coefficient differences over the RMS of b's coefficients.
double relativeRmsOfCoefficients(const RadianceVolume& a, const RadianceVolume& b) {
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < a.coeffs.size(); ++i) {
    diff += std::pow(double(a.coeffs[i]) - b.coeffs[i], 2);
    norm += std::pow(double(b.coeffs[i]), 2);
  }
  return std::sqrt(diff / norm);
}

// a += s b, coefficients and gradients (volumes on one grid).
void addScaled(RadianceVolume& a, const RadianceVolume& b, float s) {
  for (std::size_t i = 0; i < a.coeffs.size(); ++i) a.coeffs[i] += s * b.coeffs[i];
  for (std::size_t i = 0; i < a.gradients.size(); ++i) a.gradients[i] += s * b.gradients[i];
}

} // namespace

int runTimeOfDay(const std::filesystem::path& out, const std::string& skyPath) {
  const auto start = Clock::now();
  const Scene scene = demoScene(skyPath);
  // The fixed scene: the room under its sky. Without the main job's two lamps: their near field on
  // the floor, which 0.5 m probes cannot hold, would be what the errors measure, not the sky.
  Scene fixed = scene;
  fixed.meshes = {room(32)};
  fixed.sphericalLights.clear();

  // The sun as a light: a disc split off the map, and the residual map's SH. The transfer's sky
  // order is 8 so that the sun's own SH, which carries its bounce light, is a lobe of about 20
  // degrees rather than order 3's hemisphere-wide one.
  constexpr int kSkyOrder = 8;
  const SunSplit split = extractSun(*scene.environmentSources[0].latLong);
  if (!(split.sun.solidAngle > 0.0)) throw Error("no sun to extract in \"" + skyPath + "\"");
  const DiscLightFit sun = split.sun;
  const ShRgb residual = projectLatLong(split.residual, kSkyOrder);
  const ShRgb sunSh = discLight(kSkyOrder, sun.direction, sun.halfAngle, sun.radiance);
  // For the sun's bounce light, its SH windowed (Hanning): the plain truncation rings, and the
  // ringing above the horizon would enter the skylight when the sun is below it.
  const ShRgb sunBounceSh = applyWindow(sunSh, WindowKind::Hanning);
  // The sun as a sphere far away (the bake's and MovingLightProbes' light model): sin tau = r/d.
  constexpr double kSunDistance = 1000.0;
  auto sunSphere = [&](const glm::dmat3& R) {
    return SphericalLightSource{glm::vec3(R * sun.direction * kSunDistance),
                                float(kSunDistance * std::sin(sun.halfAngle)),
                                glm::vec3(sun.radiance), false};
  };

  bake::BakeSettings settings;
  settings.grid = demoGrid();
  settings.grid.boundsMin = {-1.98, 0.02, -1.98}; // to the walls: lookups beyond the grid clamp
  settings.grid.boundsMax = {1.98, 2.48, 1.98};
  settings.faceSize = 16;
  settings.bounces = 1;
  settings.analyticGradients = true;
  auto t = Clock::now();
  const TransferVolume transfer = bake::bakeTransferVolume(fixed, settings, kSkyOrder);
  bake::BakeSettings directOnly = settings;
  directOnly.bounces = 0;
  const TransferVolume direct = bake::bakeTransferVolume(fixed, directOnly, kSkyOrder);
  const double bakeSeconds = seconds(t);
  const RadianceVolume constant = relight(transfer, ShRgb(kSkyOrder)),
                       directConstant = relight(direct, ShRgb(kSkyOrder));
  bake::MovingLightProbes sunProbes(fixed, settings.grid, 64, true, kSkyOrder);

  // The room's own surfaces: per-vertex transfer with one interreflection (grey albedo, the
  // material's mean) and without, relit by the same sky; the sun's direct light by one shadow ray
  // a vertex, its bounce as the probes', from the difference of the two transfers.
  const Mesh& roomMesh = fixed.meshes[0];
  const bake::RayScene rays(fixed);
  const glm::vec3 albedo = fixed.materials[std::size_t(roomMesh.material)].albedo;
  bake::TransferSettings ts;
  ts.shOrder = kSkyOrder;
  ts.faceSize = 32;
  ts.haar = false;
  ts.bounces = 1;
  ts.albedo = (albedo.x + albedo.y + albedo.z) / 3.0f;
  ts.triangles = &roomMesh.indices;
  t = Clock::now();
  const bake::VertexTransfer surfaces =
      bake::computeTransfer(rays, roomMesh.positions, roomMesh.normals, ts);
  ts.bounces = 0;
  const bake::VertexTransfer surfacesDirect =
      bake::computeTransfer(rays, roomMesh.positions, roomMesh.normals, ts);
  const double surfaceSeconds = seconds(t);
  const glm::vec3 sunPower = glm::vec3(sun.radiance * sun.solidAngle); // E facing the small disc
  auto relitSurfaces = [&](const ShRgb& residualT, const ShRgb& sunBounceT, const glm::dvec3& s) {
    std::vector<glm::vec3> e = bake::relightSh(surfaces, residualT);
    const std::vector<glm::vec3> bounce = bake::relightSh(surfaces, sunBounceT),
                                 bounceDirect = bake::relightSh(surfacesDirect, sunBounceT);
    std::vector<glm::vec3> radiance(e.size());
    for (std::size_t v = 0; v < e.size(); ++v) {
      e[v] += bounce[v] - bounceDirect[v];
      const glm::vec3 n = roomMesh.normals[v];
      const float c = glm::dot(n, glm::vec3(s));
      if (c > 0.0f && !rays.occluded(roomMesh.positions[v] + 1e-4f * n, glm::vec3(s), 1e30f))
        e[v] += c * sunPower;
      radiance[v] = albedo / float(std::numbers::pi) * e[v];
    }
    return radiance;
  };

  // The view: the room from a corner, lit per pixel through the relit volume only.
  Scene view = fixed;
  view.environment = ShRgb();
  view.environmentSources.clear();
  view.sphericalLights.clear();
  view.camera.position = {1.7f, 1.9f, 1.7f};
  view.camera.target = {-0.4f, 0.2f, -0.4f};
  view.camera.fovYDegrees = 75.0f;
  const int size = 128;
  reference::Settings truthSettings;
  truthSettings.mode = reference::Mode::Full;
  truthSettings.bounces = settings.bounces + 1;
  truthSettings.samplesPerPixel = 512;
  auto drawRoom = [&](const RadianceVolume& volume) {
    view.lightingVolume = std::make_shared<const RadianceVolume>(volume);
    return cpu_ref::render(view, size, size);
  };
  auto drawSurfaces = [&](std::vector<glm::vec3> radiance) {
    Scene s = view;
    s.lightingVolume.reset();
    s.meshes[0].vertexRadiance = std::move(radiance);
    return cpu_ref::render(s, size, size);
  };
  auto referenceRoom = [&](const Scene& lit) {
    Scene withCamera = lit;
    withCamera.camera = view.camera;
    return reference::render(withCamera, size, size, truthSettings);
  };

  const glm::dvec3 axis = glm::normalize(glm::cross(sun.direction, glm::dvec3(0, 1, 0)));
  const Captions captions;
  std::vector<Image> rows;
  float exposure = 0.0f;
  std::ostringstream csv;
  csv << "step,degrees,sun_elevation_degrees,folded_vs_rebake_max,extracted_vs_rebake_rms,"
         "error_extracted,error_folded,error_surfaces,floor\n";
  std::printf("%4s %7s %9s %12s %12s %10s %10s %10s %8s\n", "step", "degrees", "sun elev.",
              "folded/bake", "sun/bake", "extracted", "folded", "surfaces", "floor");
  RadianceVolume relitFolded, relitSun, withSun, directSun;
  for (int step = 0; step < 24; ++step) {
    const double degrees = 15.0 * step;
    const glm::dmat3 R(glm::rotate(glm::dmat4(1.0), glm::radians(degrees), axis));
    const ShRgb residualT = rotate(residual, R), sunT = rotate(sunSh, R),
                sunBounceT = rotate(sunBounceSh, R);
    ShRgb foldedT = residualT;
    foldedT += sunT;
    const double elevation = glm::degrees(std::asin((R * sun.direction).y));

    relight(transfer, foldedT, relitFolded);
    limitGradients(relitFolded);
    Scene rebake = fixed;
    rebake.environmentSources.clear();
    rebake.environment = foldedT;
    RadianceVolume rebaked = bake::bakeVolume(rebake, settings, 0, settings.grid.probeCount());
    limitGradients(rebaked);
    const double foldedDiff = maxRelativeDifference(relitFolded, rebaked);

    relight(transfer, residualT, relitSun);
    relight(transfer, sunBounceT, withSun);
    relight(direct, sunBounceT, directSun);
    addScaled(relitSun, withSun, 1.0f); // + the sun's direct and bounce light, band-limited
    addScaled(relitSun, constant, -1.0f);
    addScaled(relitSun, directSun, -1.0f); // - its direct part, which shadow rays give sharp
    addScaled(relitSun, directConstant, 1.0f);
    sunProbes.setLights({sunSphere(R)});
    sunProbes.updateAll();
    sunProbes.addTo(relitSun, residualT);
    limitGradients(relitSun);
    rebake.environment = residualT;
    rebake.sphericalLights.push_back(sunSphere(R));
    rebaked = bake::bakeVolume(rebake, settings, 0, settings.grid.probeCount());
    limitGradients(rebaked);
    const double sunDiff = relativeRmsOfCoefficients(relitSun, rebaked);

    Scene lit = fixed;
    rotateEnvironment(lit, R);
    truthSettings.seed = std::uint64_t(step + 1);
    truthSettings.bandLimit = 0;
    const reference::Result truth = referenceRoom(lit);
    const Image extracted = drawRoom(relitSun), folded = drawRoom(relitFolded);
    const Image surfaced = drawSurfaces(relitSurfaces(residualT, sunBounceT, R * sun.direction));
    const double errExtracted = reference::score(extracted, truth).relativeRms,
                 errFolded = reference::score(folded, truth).relativeRms,
                 errSurfaces = reference::score(surfaced, truth).relativeRms;
    double floorError = std::nan("");
    if (step % 4 == 0) {
      truthSettings.bandLimit = 3; // a perfect order-3 probe at every point
      const reference::Result perfect = referenceRoom(lit);
      floorError = reference::score(perfect.image, truth, &perfect.standardError).relativeRms;
      if (exposure == 0.0f) exposure = exposureFor(truth.image);
      std::vector<Image> panels = {scaled(extracted, exposure), scaled(folded, exposure),
                                   scaled(surfaced, exposure), scaled(truth.image, exposure)};
      char label[64];
      std::snprintf(label, sizeof label, "%.0f deg, sun ", degrees);
      captions.draw(panels[0], std::string(label) + percent(errExtracted));
      captions.draw(panels[1], "folded " + percent(errFolded));
      captions.draw(panels[2], "surfaces " + percent(errSurfaces));
      captions.draw(panels[3], "reference");
      rows.push_back(strip(panels));
    }
    std::printf("%4d %7.0f %9.1f %12.2g %12.2g %9.2f%% %9.2f%% %9.2f%% %8s\n", step, degrees,
                elevation, foldedDiff, sunDiff, 100 * errExtracted, 100 * errFolded,
                100 * errSurfaces, std::isnan(floorError) ? "-" : percent(floorError).c_str());
    std::fflush(stdout);
    csv << step << "," << degrees << "," << elevation << "," << foldedDiff << "," << sunDiff << ","
        << errExtracted << "," << errFolded << "," << errSurfaces << ",";
    if (!std::isnan(floorError)) csv << floorError;
    csv << "\n";
  }
  io::saveText((out / "time_of_day.csv").string(), csv.str());
  io::saveImage((out / "time_of_day.png").string(), strip(rows, true));
  std::printf("transfer bakes %.1f s (%zu probes), surface transfer %.1f s (%zu vertices), total "
              "%.1f s; wrote %s/time_of_day.*\n",
              bakeSeconds, settings.grid.probeCount(), surfaceSeconds, roomMesh.positions.size(),
              seconds(start), out.string().c_str());
  return 0;
}

} // namespace prtlight::demo
