#pragma once
// Moving spherical lights in a relit fixed scene (docs/relighting.md): the probes' direct light
// from lights that move at run time, with visibility against the fixed scene. Each probe's share
// of each light is its exact cap SH minus its blocked cap directions (visibleSphereLight, the
// bake's own light term: `samples` shadow rays per probe and light), and the gradient is the
// closed form (sphereLightGradient) times the visible fraction, as analytic bakes have it.
// Probes are refreshed round-robin within a per-call budget, so a moved light reaches every
// probe after probeCount / budget calls (the documented latency), and the old light stays until
// then. A light also hides what lies behind it: where a probe's unblocked cap directions would
// see the sky past the light, the sky's share is taken out again (an N^2 x M^2 matrix per probe,
// from the same cap samples), so a relit sky plus moved lights is the bake of the scene with the
// lights there. Not included: a moving light's bounces off the scene's surfaces, and the bounce
// light it hides.
#include <cstddef>
#include <vector>

#include <prtlight/bake/bake.hpp>
#include <prtlight/scene/scene.hpp>
#include <prtlight/volume/volume.hpp>

namespace prtlight::bake {

class MovingLightProbes {
public:
  // The fixed scene's geometry (its lights, sky and materials are not used) and the probe grid
  // (the relit volume's). Throws Error for a bad grid or sample count (1..65536).
  // skyOrder: the relit sky's order (the transfer's M), for the sky each light hides; 0: none.
  MovingLightProbes(const Scene& fixedScene, const VolumeGrid& grid, int samples = 64,
                    bool gradients = true, int skyOrder = 0);
  MovingLightProbes(const MovingLightProbes&) = delete;
  MovingLightProbes& operator=(const MovingLightProbes&) = delete;

  // The lights from now on; probes take them in at their next refresh. Throws Error for a
  // non-finite position, radius or radiance, or a negative radius or radiance.
  void setLights(std::vector<SphericalLightSource> lights);
  // Refreshes the next `probeBudget` probes (round-robin, multithreaded); returns how many.
  std::size_t update(std::size_t probeBudget);
  // Refreshes every probe (update(probeCount())).
  void updateAll() { update(grid_.probeCount()); }
  // Adds each probe's current light SH (and gradients, when both have them) to `relit`, a
  // volume on the same grid relit under `sky`, less the sky the lights hide. Throws Error for
  // another grid.
  void addTo(RadianceVolume& relit, const ShRgb& sky = ShRgb()) const;
  std::size_t calls() const { return calls_; } // update() calls so far

private:
  Scene scene_; // the fixed geometry and the current lights
  RayScene rays_;
  VolumeGrid grid_;
  int samples_;
  bool gradients_;
  int skyOrder_;
  std::vector<float> hiddenSky_; // [probe][probe coeff i][sky coeff j]: sum y_i y_j weight
  std::size_t cursor_ = 0, calls_ = 0;
  std::vector<float> rows_; // [probe][coeff][rgb], then with gradients [axis][coeff][rgb]
};

} // namespace prtlight::bake
