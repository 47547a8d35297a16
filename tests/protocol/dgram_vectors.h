// The datagram vectors: protocol 1.0's four and one of each 1.1 kind.
#pragma once

#include "vector_writer.h"

namespace fovea::vectors {

void write_datagram_vectors(const VectorWriter& w);

} // namespace fovea::vectors
