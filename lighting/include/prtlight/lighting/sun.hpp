#pragma once
// Dominant-light extraction: split a lat-long map into a disc light (direction, half-angle,
// uniform radiance) and a residual map, so that a low-order SH of the residual plus the disc's
// exact zonal form holds a small bright sun that SH alone cannot.
#include <glm/vec3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

struct DiscLightFit {
  glm::dvec3 direction{0, 1, 0};
  double halfAngle = 0.0;   // radians; the cap has the solid angle of the extracted region
  glm::dvec3 radiance{0.0}; // uniform over the cap, above the surrounding sky level
  double solidAngle = 0.0;
};

struct SunSplit {
  DiscLightFit sun;
  Image residual; // the map with the sun replaced by the level of the sky around it
};

// Region: the 4-connected set (wrapping in u) of texels around the brightest one whose luminance
// is at least `threshold` times the peak. Direction: the region's radiance-weighted mean
// direction. Radiance: the region's energy above the surrounding ring's level, spread uniformly
// over a cap of the region's solid angle.
SunSplit extractSun(const Image& latLong, double threshold = 0.05);

// Sloan08's optimal directional light from the band-1 coefficients (luminance): the direction
// (-c_{1,1}, -c_{1,-1}, c_{1,0}) normalised. Throws Error when band 1 is zero.
glm::dvec3 optimalDirectionalLight(const ShRgb& coeffs);

} // namespace prtlight
