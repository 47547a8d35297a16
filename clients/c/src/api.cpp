// fovea_open / control / subscriptions: the client-level C ABI.
#include <stdlib.h>

#include <cstring>
#include <new>

#include "client.h"
#include "error.h"
#include "fovea_names.h"
#include "fovea_os.h"

using namespace fovea::client;

namespace {

std::string default_runtime_dir() {
    char dir[4096];
    fovea_default_runtime_dir(dir, sizeof dir);
    return dir;
}

int ok_or_daemon_error(const std::string& reply) {
    // Answers start {"ok":true or {"ok":false; anything else is a protocol error.
    if (reply.rfind("{\"ok\":true", 0) == 0) return FOVEA_OK;
    if (reply.rfind("{\"ok\":false", 0) == 0) return fail(FOVEA_ERR_DAEMON, "daemon: {}", reply);
    return fail(FOVEA_ERR_PROTOCOL, "unexpected control answer: {}", reply.substr(0, 200));
}

int change(fovea_client* c, uint32_t stream, bool on) {
    if (!c || stream >= FOVEA_STREAM_COUNT) return fail(FOVEA_ERR_ARGUMENT, "bad client or stream {}", stream);
    std::string reply;
    int r = control_request(c, fmt::format("{{\"cmd\":\"{}\",\"streams\":[{}]}}",
                                           on ? "subscribe" : "unsubscribe", stream), reply);
    if (r != FOVEA_OK) return r;
    r = ok_or_daemon_error(reply);
    if (r == FOVEA_OK) {
        if (on) c->subscribed |= 1u << stream;
        else c->subscribed &= ~(1u << stream);
    }
    return r;
}

} // namespace

extern "C" {

int fovea_open(fovea_client** out, const char* runtime_dir) {
    if (!out) return fail(FOVEA_ERR_ARGUMENT, "out is NULL");
    *out = nullptr;
    auto* c = new (std::nothrow) fovea_client;
    if (!c) return fail(FOVEA_ERR_SYSTEM, "out of memory");
    c->runtime_dir = runtime_dir && *runtime_dir ? runtime_dir : default_runtime_dir();
    while (c->runtime_dir.size() > 1 && c->runtime_dir.back() == '/') c->runtime_dir.pop_back();
    if (char* abs = realpath(c->runtime_dir.c_str(), nullptr)) {
        c->runtime_dir = abs;
        free(abs);
    }
    char name[FOVEA_SHM_NAME_MAX];
    fovea_shm_name(c->runtime_dir.c_str(), name);
    c->shm_name = name;
    int r = attach(c);
    if (r != FOVEA_OK) {
        delete c;
        return r;
    }
    *out = c;
    return FOVEA_OK;
}

void fovea_close(fovea_client* c) {
    if (!c) return;
    if (c->ctl_fd >= 0) close(c->ctl_fd); // the daemon drops our declared needs
    detach(c);
    delete c;
}

uint64_t fovea_generation(const fovea_client* c) { return c ? c->generation : 0; }

int fovea_header(fovea_client* c, fovea_shm_header* out) {
    if (!c || !out) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    check_restart(c, false);
    std::memcpy(out, c->hdr(), sizeof *out);
    return FOVEA_OK;
}

int fovea_stream_by_name(fovea_client* c, const char* name, uint32_t* id) {
    if (!c || !name || !id) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    const fovea_shm_header* h = c->hdr();
    for (uint32_t i = 0; i < h->stream_count; ++i)
        if (strncmp(h->streams[i].name, name, sizeof h->streams[i].name) == 0) {
            *id = i;
            return FOVEA_OK;
        }
    return fail(FOVEA_ERR_ARGUMENT, "no stream named \"{}\"", name);
}

int fovea_subscribe(fovea_client* c, uint32_t stream) { return change(c, stream, true); }
int fovea_unsubscribe(fovea_client* c, uint32_t stream) { return change(c, stream, false); }

int fovea_control(fovea_client* c, const char* request, char* response, size_t cap) {
    if (!c || !request || (!response && cap)) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    if (std::strchr(request, '\n')) return fail(FOVEA_ERR_ARGUMENT, "request must be one line");
    std::string reply;
    int r = control_request(c, request, reply);
    if (r != FOVEA_OK) return r;
    if (cap) {
        if (reply.size() + 1 > cap) return fail(FOVEA_ERR_ARGUMENT, "response needs {} bytes", reply.size() + 1);
        std::memcpy(response, reply.c_str(), reply.size() + 1);
    }
    return ok_or_daemon_error(reply);
}

} // extern "C"
