#pragma once
// The names docs/host-app.md's prose defines around its code fragments, declared only: each
// fragment must bring, with the includes it shows, everything it uses of them.
#include <memory>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace prtlight {
struct Scene;
struct Image;
namespace gl {
class Lighting;
}
} // namespace prtlight

extern prtlight::Scene scene;            // the lighting the application describes
extern unsigned program;                 // the application's linked GL program
extern glm::vec3 objectCentre;           // where the lit object is
extern double t;                         // the frame's time
glm::vec3 animatedPosition(double time); // the application's animation
glm::dmat3 skyRotation(double time);     // the sky's turn (time of day)
extern std::shared_ptr<const prtlight::Image> skyImage; // a lat-long map the application loaded
// Step 3's object, kept by the application from one frame to the next.
extern std::unique_ptr<prtlight::gl::Lighting> lighting;
