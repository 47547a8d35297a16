// Creating the segment's shared-memory object under a name clients find.
// /dev/shm is world-writable: another user may already hold the canonical
// name (fovea_names.h). The daemon then takes the canonical name plus a
// random suffix and says so in RUNTIME/segment, which only it can write.
#pragma once

#include <string>

namespace fovea {

// Creates a fresh object (O_EXCL, mode 0640) and returns its fd; name gets
// the name used. A stale object of ours under the canonical name is
// replaced. Throws std::runtime_error naming what failed.
int create_segment_object(const std::string& runtime_dir, std::string& name);

} // namespace fovea
