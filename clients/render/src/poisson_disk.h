// Deterministic Poisson-disk tap sets in the unit disk (Mitchell's
// best-candidate algorithm, fixed seed): same taps on every run and GPU.
// The algorithm is progressive: every prefix of a set is itself well spread.
#pragma once

#include <glm/glm.hpp>

#include <vector>

namespace fovea::render {

std::vector<glm::vec2> poisson_disk(int count, unsigned seed = 1u);

// Point i of a progressive low-discrepancy lens sampling (Halton 2,3 mapped
// to the disk of radius 1 with uniform area density). Any prefix is well spread.
glm::vec2 lens_sample(int i);

} // namespace fovea::render
