// The daemon's listening Unix sockets (control: stream, commands: seqpacket):
// one place for the path check, the stale-path unlink and the 0660 mode.
#pragma once

#include <string>

namespace fovea {

// A non-blocking, close-on-exec listening socket of type (SOCK_STREAM,
// SOCK_SEQPACKET) at path, group-accessible. Throws std::runtime_error naming
// what ("control socket") and the path.
int listen_unix(const std::string& path, int type, const char* what);

} // namespace fovea
