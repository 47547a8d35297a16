// Attaching to the daemon's segment and talking to its control socket.
#include "client.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "error.h"
#include "fovea_names.h"
#include "fovea_os.h"

namespace fovea::client {

int64_t mono_ns() { return fovea_mono_ns(); }

int attach(fovea_client* c) {
    int fd = shm_open(c->shm_name.c_str(), O_RDONLY | O_CLOEXEC, 0);
    if (fd < 0)
        return fail(FOVEA_ERR_NO_DAEMON, "no daemon in {} (shm {}: {})", c->runtime_dir, c->shm_name,
                    std::strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0 || size_t(st.st_size) < sizeof(fovea_shm_header)) {
        close(fd);
        return fail(FOVEA_ERR_PROTOCOL, "shm {} is too small to be a Fovea segment", c->shm_name);
    }
    void* p = mmap(nullptr, size_t(st.st_size), PROT_READ, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) return fail(FOVEA_ERR_SYSTEM, "mmap {}: {}", c->shm_name, std::strerror(errno));
    int r = fovea_check_header(static_cast<const fovea_shm_header*>(p), size_t(st.st_size));
    if (r == FOVEA_OK &&
        __atomic_load_n(&static_cast<const fovea_shm_header*>(p)->state, __ATOMIC_ACQUIRE) == FOVEA_SHM_STATE_STARTING)
        r = fail(FOVEA_ERR_NO_DAEMON, "daemon in {} is still starting", c->runtime_dir);
    if (r != FOVEA_OK) {
        munmap(p, size_t(st.st_size));
        return r;
    }
    detach(c);
    c->base = static_cast<const uint8_t*>(p);
    c->size = size_t(st.st_size);
    c->ino = st.st_ino;
    c->generation = c->hdr()->generation;
    map_waits(c);
    ++c->epoch;
    c->last_check_ns = mono_ns();
    return FOVEA_OK;
}

uint32_t known_size(const fovea_stream_desc& d) {
    const uint32_t known = fovea_record_size(d.record_type);
    if (!known) return d.record_size;
    return d.record_size >= known ? known : 0;
}

void detach(fovea_client* c) {
    unmap_waits(c);
    if (c->base) munmap(const_cast<uint8_t*>(c->base), c->size);
    c->base = nullptr;
    c->size = 0;
}

bool check_restart(fovea_client* c, bool force) {
    int64_t now = mono_ns();
    bool closed = __atomic_load_n(&c->hdr()->state, __ATOMIC_ACQUIRE) == FOVEA_SHM_STATE_CLOSED;
    if (!force && !closed && now - c->last_check_ns < 200'000'000) return false;
    c->last_check_ns = now;
    if (c->redeclare_pending) redeclare(c); // an earlier attempt found no control socket yet
    int fd = shm_open(c->shm_name.c_str(), O_RDONLY | O_CLOEXEC, 0);
    if (fd < 0) return false; // gone and not back yet: keep the old mapping for now
    struct stat st;
    bool same = fstat(fd, &st) == 0 && st.st_ino == c->ino;
    close(fd);
    if (same) return false;
    uint64_t old = c->generation;
    if (attach(c) != FOVEA_OK) return false; // new daemon still initialising: try later
    if (c->generation == old) return false;
    c->redeclare_pending = true;
    redeclare(c); // the new daemon must learn this client's needs at once
    return true;
}

namespace {

int connect_control(fovea_client* c) {
    std::string path = c->runtime_dir + "/" FOVEA_CONTROL_SOCKET;
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.size() >= sizeof a.sun_path) return fail(FOVEA_ERR_ARGUMENT, "socket path too long: {}", path);
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return fail(FOVEA_ERR_SYSTEM, "socket: {}", std::strerror(errno));
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        int e = errno;
        close(fd);
        return fail(FOVEA_ERR_NO_DAEMON, "control socket {}: {}", path, std::strerror(e));
    }
    c->ctl_fd = fd;
    return FOVEA_OK;
}

int roundtrip(int fd, const std::string& line, std::string& reply) {
    std::string msg = line + "\n";
    for (size_t off = 0; off < msg.size();) {
        ssize_t n = send(fd, msg.data() + off, msg.size() - off, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return fail(FOVEA_ERR_NO_DAEMON, "control socket send: {}", std::strerror(errno));
        off += size_t(n);
    }
    reply.clear();
    int64_t deadline = mono_ns() + 5'000'000'000;
    char buf[4096];
    for (;;) {
        int left = int((deadline - mono_ns()) / 1'000'000);
        if (left <= 0) return fail(FOVEA_ERR_TIMEOUT, "control socket: no answer within 5 s");
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, left) <= 0) continue;
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return fail(FOVEA_ERR_NO_DAEMON, "control socket closed by the daemon");
        reply.append(buf, size_t(n));
        size_t nl = reply.find('\n');
        if (nl != std::string::npos) {
            reply.resize(nl);
            return FOVEA_OK;
        }
        if (reply.size() > (16u << 20)) return fail(FOVEA_ERR_PROTOCOL, "control answer over 16 MiB");
    }
}

// Redeclares subscriptions on a fresh connection (after a daemon restart),
// by name: a new daemon's ids may differ. Names are [a-z0-9_.@-], no escaping.
int resubscribe(fovea_client* c) {
    if (c->subscribed.empty()) return FOVEA_OK;
    std::string names;
    for (const auto& n : c->subscribed) names += (names.empty() ? "\"" : ",\"") + n + "\"";
    std::string reply;
    return roundtrip(c->ctl_fd, "{\"cmd\":\"subscribe\",\"streams\":[" + names + "]}", reply);
}

} // namespace

void redeclare(fovea_client* c) {
    std::lock_guard lk(c->ctl_mu);
    if (c->ctl_fd >= 0) close(c->ctl_fd);
    c->ctl_fd = -1;
    if (c->subscribed.empty()) {
        c->redeclare_pending = false;
        return;
    }
    if (connect_control(c) != FOVEA_OK) return; // still pending: retried at the next restart check
    if (resubscribe(c) != FOVEA_OK) {
        close(c->ctl_fd);
        c->ctl_fd = -1;
        return;
    }
    c->redeclare_pending = false;
}

int control_request(fovea_client* c, const std::string& line, std::string& reply) {
    std::lock_guard lk(c->ctl_mu);
    for (int attempt = 0; attempt < 2; ++attempt) {
        if (c->ctl_fd < 0) {
            int r = connect_control(c);
            if (r != FOVEA_OK) return r;
            r = resubscribe(c);
            if (r != FOVEA_OK) {
                close(c->ctl_fd);
                c->ctl_fd = -1;
                return r;
            }
        }
        int r = roundtrip(c->ctl_fd, line, reply);
        if (r == FOVEA_OK) return r;
        // Stale connection (daemon restarted), or a timeout whose late answer
        // would be read as the next request's: reconnect (redeclaring needs).
        close(c->ctl_fd);
        c->ctl_fd = -1;
        if (r == FOVEA_ERR_TIMEOUT) return r;
    }
    return fail(FOVEA_ERR_NO_DAEMON, "control socket: daemon not answering");
}

} // namespace fovea::client

uint32_t fovea_client::find(const char* name) const {
    const uint32_t n = stream_total();
    for (uint32_t i = 0; i < n; ++i)
        if (strncmp(desc(i).name, name, FOVEA_STREAM_NAME_MAX) == 0) return i;
    return UINT32_MAX;
}
