#include <prtlight/scene/environment.hpp>

#include <prtlight/core/error.hpp>
#include <prtlight/lighting/envmap.hpp>
#include <prtlight/lighting/haar.hpp>
#include <prtlight/sh/rotation.hpp>

#include <utility>

namespace prtlight {

Environment Environment::fromMap(std::shared_ptr<const Image> latLong, int order, int cubeFace) {
  if (!latLong || latLong->width < 1 || latLong->height < 1)
    throw Error("an environment map needs at least one texel");
  if (cubeFace < 1 || (cubeFace & (cubeFace - 1)) != 0)
    throw Error("the environment's cube face size must be a power of two, got " +
                std::to_string(cubeFace));
  Environment e;
  e.mapSh_ = projectLatLong(*latLong, order); // checks the order and the texels
  e.latLong_ = std::move(latLong);
  e.order_ = order;
  e.cubeFace_ = cubeFace;
  return e;
}

Environment Environment::fromScene(const Scene& scene) {
  Environment e;
  e.mapSh_ = scene.environment;
  e.order_ = scene.environment.order;
  e.sources_ = scene.environmentSources;
  e.window_ = scene.environmentWindow;
  e.windowCutoff_ = scene.environmentWindowCutoff;
  return e;
}

void Environment::setRotation(const glm::dmat3& R) {
  checkRotation(R);
  if (R == rotation_) return;
  rotation_ = R;
  dirty_ = true;
}

void Environment::setHaar(std::optional<Haar> haar) {
  if (haar && !latLong_) throw Error("the Haar path needs an environment map, not fixed SH");
  if (haar && haar->keep == 0) throw Error("the Haar path must keep at least one term");
  if (haar && !(haar->blurRadians >= 0.0 && haar->blurRadians < 10.0))
    throw Error("the Haar pre-blur must be a finite angle >= 0 (radians)");
  if (haar == haar_) return;
  haar_ = haar;
  dirty_ = true;
}

void Environment::setWindow(WindowKind kind, double cutoff) {
  if (!(cutoff >= 0.0 && cutoff < 1e6)) throw Error("the window cutoff must be finite and >= 0");
  window_ = kind;
  windowCutoff_ = cutoff;
}

void Environment::update() {
  if (!dirty_) return;
  dirty_ = false;
  ++revision_;
  if (order_ == 0) {
    turned_ = mapSh_;
  } else if (haar_) {
    if (!cube_) cube_ = std::make_shared<const CubeMap>(resampleToCube(*latLong_, cubeFace_));
    turned_ = haarReprojectedSh(*cube_, rotation_, haar_->keep, haar_->blurRadians, order_);
  } else {
    turned_ = rotate(mapSh_, rotation_);
  }
}

const ShRgb& Environment::radianceSh() {
  update();
  return turned_;
}

std::uint64_t Environment::revision() {
  update();
  return revision_;
}

void Environment::applyTo(Scene& scene) {
  scene.environment = radianceSh();
  scene.environmentWindow = window_;
  scene.environmentWindowCutoff = windowCutoff_;
  scene.environmentSources = sources_;
  for (EnvironmentSource& s : scene.environmentSources) s.rotation = rotation_ * s.rotation;
  if (latLong_) {
    EnvironmentSource map;
    map.kind = EnvironmentSource::Kind::LatLongMap;
    map.latLong = latLong_;
    map.rotation = rotation_;
    scene.environmentSources = {map};
  }
}

} // namespace prtlight
