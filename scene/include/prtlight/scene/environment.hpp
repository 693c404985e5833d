#pragma once
// The distant environment as a host lights with it frame by frame: a map (or fixed SH), its
// orientation, the deringing window, and the path from the turned map to the SH the renderers
// use. Two paths (the seed's "Light Representation"): SH rotation of the map's SH, exact for the
// band-limited light and cheap every frame; or the Haar re-projection, the cube map turned in
// image space with a pre-blur and its K most significant wavelet terms kept, for all-frequency
// light (haarReprojectedSh). The map's SH, its cube faces and the last Haar result are cached, so
// a frame recomputes only what its changes need; `revision()` tells a caller when the SH moved.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <glm/mat3x3.hpp>

#include <prtlight/core/image.hpp>
#include <prtlight/lighting/irradiance.hpp>
#include <prtlight/scene/scene.hpp>
#include <prtlight/sh/coeffs.hpp>

namespace prtlight {

class Environment {
public:
  struct Haar {
    std::size_t keep = 300;   // wavelet terms kept over the six faces, per channel
    double blurRadians = 0.0; // Gaussian pre-blur on the sphere before the terms are chosen
    bool operator==(const Haar&) const = default;
  };

  // A lat-long radiance map (first row +Y): projected to SH of `order` (1..kMaxOrder) now, and
  // resampled to cube faces of `cubeFace` (a power of two) on first use of the Haar path. Throws
  // Error for an empty map or non-finite texels (as projectLatLong).
  static Environment fromMap(std::shared_ptr<const Image> latLong, int order = 5,
                             int cubeFace = 64);
  // A scene's own environment (its SH, window and sources, e.g. from a scene file): rotation
  // turns it on top of the sources' own orientations; the Haar path does not apply.
  static Environment fromScene(const Scene& scene);

  // Active rotation: light the map sends from d arrives from R d. Throws Error unless R is a
  // rotation (orthonormal, determinant +1, to 1e-6).
  void setRotation(const glm::dmat3& R);
  // The Haar path with these settings, or SH rotation (nullopt, the default). Throws Error for a
  // fixed-SH environment (no map to re-project) or keep == 0.
  void setHaar(std::optional<Haar> haar);
  void setWindow(WindowKind kind, double cutoff = 0.0);

  const glm::dmat3& rotation() const { return rotation_; }
  const std::optional<Haar>& haar() const { return haar_; }
  bool hasMap() const { return latLong_ != nullptr; }

  // The turned radiance SH for the current settings (computed on the first call after a change).
  const ShRgb& radianceSh();
  // Counts the changes of radianceSh() since construction: a caller that uploads lighting keeps
  // the last revision it saw and uploads again only when it moved.
  std::uint64_t revision();

  // Puts this environment into `scene`: its SH and window for the SH renderers and the bake, and
  // the map itself (or fromScene's sources), turned, as the environment's sources for the
  // reference renderer, which sees the full-resolution light, not the Haar approximation.
  void applyTo(Scene& scene);

private:
  Environment() = default;
  void update();

  std::shared_ptr<const Image> latLong_;
  std::vector<EnvironmentSource> sources_; // fromScene's, in their own orientations
  ShRgb mapSh_;                            // the light's SH in its own frame
  int order_ = 0, cubeFace_ = 64;
  std::shared_ptr<const CubeMap> cube_; // made on first use of the Haar path
  glm::dmat3 rotation_{1.0};
  std::optional<Haar> haar_;
  WindowKind window_ = WindowKind::None;
  double windowCutoff_ = 0.0;
  bool dirty_ = true;
  ShRgb turned_;
  std::uint64_t revision_ = 0;
};

} // namespace prtlight
