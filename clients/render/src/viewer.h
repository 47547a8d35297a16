// The interactive / headless viewing loop of fovea-view.
#pragma once

#include "options.h"

namespace fovea::render {

int run_viewer(const Options& o);

} // namespace fovea::render
