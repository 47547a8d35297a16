// fovea_open / control / subscriptions: the client-level C ABI.
#include <stdlib.h>

#include <cstring>
#include <new>

#include "client.h"
#include "error.h"
#include "fovea_names.h"
#include "fovea_os.h"
#include "fovea_ring.h"
#include "sigbus_guard.h"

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

std::string stream_name(const fovea_client* c, uint32_t id) {
    const char* n = c->desc(id).name;
    return std::string(n, strnlen(n, FOVEA_STREAM_NAME_MAX));
}

// Declared by name, so that a restarted daemon (whose ids may differ) is told
// the same streams again.
int change(fovea_client* c, uint32_t stream, bool on) {
    if (!c) return fail(FOVEA_ERR_ARGUMENT, "NULL client");
    check_restart(c, false);
    if (stream >= c->stream_total())
        return fail(FOVEA_ERR_ARGUMENT, "no stream {} (the daemon has {})", stream, c->stream_total());
    const std::string name = stream_name(c, stream);
    std::string reply;
    int r = control_request(c, fmt::format("{{\"cmd\":\"{}\",\"streams\":[\"{}\"]}}",
                                           on ? "subscribe" : "unsubscribe", name), reply);
    if (r != FOVEA_OK) return r;
    r = ok_or_daemon_error(reply);
    if (r == FOVEA_OK) {
        if (on) c->subscribed.insert(name);
        else c->subscribed.erase(name);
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

int fovea_stream_find(fovea_client* c, const char* name, uint32_t* id) {
    if (!c || !name || !id) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    check_restart(c, false);
    uint32_t i = c->find(name);
    if (i == UINT32_MAX) {
        std::string known;
        for (uint32_t k = 0; k < c->stream_total(); ++k) known += (k ? ", " : "") + stream_name(c, k);
        return fail(FOVEA_ERR_ARGUMENT, "no stream named \"{}\" (the daemon has {})", name, known);
    }
    *id = i;
    return FOVEA_OK;
}

int fovea_shm_guard(const void* base, size_t size) { return guard_mapping(base, size); }
int fovea_shm_guard_tripped(int slot) { return guard_tripped(slot) ? 1 : 0; }
void fovea_shm_unguard(int slot) { unguard_mapping(slot); }
void fovea_acquire_fence(void) { __atomic_thread_fence(__ATOMIC_ACQUIRE); }

int fovea_stream_by_name(fovea_client* c, const char* name, uint32_t* id) { return fovea_stream_find(c, name, id); }

uint32_t fovea_stream_count(fovea_client* c) {
    if (!c) return 0;
    check_restart(c, false);
    return c->stream_total();
}

int fovea_stream_info_get(fovea_client* c, uint32_t id, fovea_stream_info* info) {
    if (!c || !info) return fail(FOVEA_ERR_ARGUMENT, "NULL argument");
    // This is the struct's first version: every caller's is at least as long.
    if (info->size < sizeof(fovea_stream_info))
        return fail(FOVEA_ERR_ARGUMENT, "fovea_stream_info.size {} is too small (set it to sizeof)", info->size);
    if (id >= c->stream_total()) return fail(FOVEA_ERR_ARGUMENT, "no stream {} (the daemon has {})", id, c->stream_total());
    const fovea_stream_desc& d = c->desc(id);
    fovea_stream_info out{};
    out.size = sizeof out;
    out.id = id;
    out.record_type = d.record_type;
    out.record_size = d.record_size;
    out.known_size = known_size(d);
    out.slot_count = d.slot_count;
    const fovea_stream_desc& live = c->live(id); // its atomics; the rest from the validated copy
    out.active = (__atomic_load_n(&live.flags, __ATOMIC_ACQUIRE) & FOVEA_STREAM_ACTIVE) ? 1 : 0;
    out.published = fovea_ring_write_seq(&live);
    std::memcpy(out.name, d.name, sizeof out.name);
    out.name[sizeof out.name - 1] = 0;
    std::memcpy(info, &out, sizeof out); // a caller built against a newer, longer struct keeps its tail
    return FOVEA_OK;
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
