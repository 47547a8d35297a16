// Scene factory and per-scene defaults.
#pragma once

#include "dof_math.h"
#include "options.h"
#include "scene.h"

#include <memory>

namespace fovea::render {

// Needs a current GL context. Throws on a bad DEM.
std::unique_ptr<Scene> make_scene(const Options& o);

// The lens of a scene: the seed leaves a and f "selected empirically to suit
// the scene's dimensions"; room: 36 mm (f/1.4 at 50 mm), terrain: 0.6 m so
// that a 40 m-high flight shows depth of field at all. --aperture overrides.
Lens scene_lens(const Options& o);

} // namespace fovea::render
