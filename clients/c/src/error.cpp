#include "error.h"

#include "fovea/fovea.h"

namespace fovea::client {

std::string& last_error() {
    thread_local std::string msg;
    return msg;
}

} // namespace fovea::client

using fovea::client::last_error;

extern "C" {

const char* fovea_last_error(void) { return last_error().c_str(); }

const char* fovea_result_name(int r) {
    switch (r) {
    case FOVEA_OK: return "ok";
    case FOVEA_ERR_NO_DAEMON: return "no daemon";
    case FOVEA_ERR_PROTOCOL: return "protocol error";
    case FOVEA_ERR_TIMEOUT: return "timeout";
    case FOVEA_ERR_NO_DATA: return "no data";
    case FOVEA_ERR_ARGUMENT: return "bad argument";
    case FOVEA_ERR_SYSTEM: return "system error";
    case FOVEA_ERR_DAEMON: return "daemon error";
    case FOVEA_ERR_RESTARTED: return "daemon restarted";
    case FOVEA_ERR_STALE: return "daemon stale";
    default: return "unknown result";
    }
}

int fovea_abi_version(void) { return FOVEA_ABI_VERSION; }

} // extern "C"
