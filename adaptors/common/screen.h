// The screen geometry adaptors, the daemon and the emulators share. One
// definition: the stages' ViewGeometry (pure, dependency-free), under the
// name the configuration uses.
#pragma once

#include "geometry.h" // daemon/stages/geometry.h

namespace fovea {

using Screen = ViewGeometry;

} // namespace fovea
