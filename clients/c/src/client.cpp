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
#include "sigbus_guard.h"

namespace fovea::client {

int64_t mono_ns() { return fovea_mono_ns(); }

namespace {

// The runtime folder's owner is the one uid trusted to run the daemon: a
// folder others may write to could hold anyone's socket or pointer file.
int folder_owner(const fovea_client* c, uid_t* owner) {
    struct stat st;
    if (stat(c->runtime_dir.c_str(), &st) != 0)
        return fail(FOVEA_ERR_NO_DAEMON, "no daemon in {}: {}", c->runtime_dir, std::strerror(errno));
    if (!S_ISDIR(st.st_mode)) return fail(FOVEA_ERR_NO_DAEMON, "runtime folder {} is not a folder", c->runtime_dir);
    if (st.st_mode & 022)
        return fail(FOVEA_ERR_PROTOCOL, "runtime folder {} is writable by others (mode {:o}): not trusted",
                    c->runtime_dir, st.st_mode & 07777);
    *owner = st.st_uid;
    return FOVEA_OK;
}

// A segment is the daemon's only if the folder's owner made it and nobody
// else may write it (another user could pre-create the predictable name).
int check_owner(const fovea_client* c, const struct stat& st, const std::string& what) {
    if (!S_ISREG(st.st_mode)) return fail(FOVEA_ERR_PROTOCOL, "{} is not a regular file", what);
    if (st.st_uid != c->owner && st.st_uid != 0) // root may hold anything anyway
        return fail(FOVEA_ERR_PROTOCOL, "{} belongs to uid {}, not to uid {} who owns {}: not the daemon's (spoofed or "
                    "squatted name)", what, st.st_uid, c->owner, c->runtime_dir);
    if (st.st_mode & 022)
        return fail(FOVEA_ERR_PROTOCOL, "{} is writable by others (mode {:o}): not trusted", what, st.st_mode & 07777);
    return FOVEA_OK;
}

// The segment's name, into out: the canonical one, unless the daemon found it
// squatted and named another in RUNTIME/segment (owned by the folder's
// owner). Allocation-free: check_restart asks every 200 ms inside reads.
void segment_name(const fovea_client* c, char (&out)[fovea_client::kShmNameCap]) {
    std::memcpy(out, c->canonical_shm, sizeof c->canonical_shm);
    int fd = open(c->segment_file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) return;
    char buf[fovea_client::kShmNameCap] = {}; // canonical + "." + 16 hex digits, a newline
    struct stat st;
    const bool trusted = fstat(fd, &st) == 0 && check_owner(c, st, c->segment_file) == FOVEA_OK;
    ssize_t n = trusted ? read(fd, buf, sizeof buf - 1) : -1;
    close(fd);
    size_t len = n > 0 ? size_t(n) : 0;
    while (len > 0 && buf[len - 1] == '\n') --len;
    buf[len] = 0;
    if (fovea_shm_name_valid(buf, c->canonical_shm)) std::memcpy(out, buf, sizeof buf);
}

} // namespace

int attach(fovea_client* c) {
    if (int r = folder_owner(c, &c->owner); r != FOVEA_OK) return r;
    c->segment_file = c->runtime_dir + "/" FOVEA_SEGMENT_FILE; // fixed from here: check_restart reuses them
    fovea_shm_name(c->runtime_dir.c_str(), c->canonical_shm);
    char name[fovea_client::kShmNameCap];
    segment_name(c, name);
    c->shm_name = name;
    int fd = shm_open(c->shm_name.c_str(), O_RDONLY | O_CLOEXEC, 0);
    if (fd < 0)
        return fail(FOVEA_ERR_NO_DAEMON, "no daemon in {} (shm {}: {})", c->runtime_dir, c->shm_name,
                    std::strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return fail(FOVEA_ERR_SYSTEM, "fstat shm {}: {}", c->shm_name, std::strerror(e));
    }
    if (int r = check_owner(c, st, "shm " + c->shm_name); r != FOVEA_OK) {
        close(fd);
        return r;
    }
    if (size_t(st.st_size) < sizeof(fovea_shm_header)) {
        close(fd);
        return fail(FOVEA_ERR_PROTOCOL, "shm {} is too small to be a Fovea segment", c->shm_name);
    }
    const size_t size = size_t(st.st_size);
    void* p = mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
    close(fd);
    if (p == MAP_FAILED) return fail(FOVEA_ERR_SYSTEM, "mmap {}: {}", c->shm_name, std::strerror(errno));
    const int guard = guard_mapping(p, size); // from here a truncation reads zeros instead of SIGBUS
    Layout layout;
    int r = read_layout(p, size, layout);
    if (guard_tripped(guard)) r = fail(FOVEA_ERR_PROTOCOL, "shm {} was truncated while being read", c->shm_name);
    if (r == FOVEA_OK &&
        __atomic_load_n(&static_cast<const fovea_shm_header*>(p)->state, __ATOMIC_ACQUIRE) == FOVEA_SHM_STATE_STARTING)
        r = fail(FOVEA_ERR_NO_DAEMON, "daemon in {} is still starting", c->runtime_dir);
    if (r != FOVEA_OK) {
        unguard_mapping(guard);
        munmap(p, size);
        return r;
    }
    detach(c);
    c->base = static_cast<const uint8_t*>(p);
    c->size = size;
    c->guard = guard;
    c->ino = st.st_ino;
    c->layout = std::move(layout);
    c->generation = c->layout.head.generation;
    map_waits(c);
    ++c->epoch;
    c->last_check_ns = mono_ns();
    c->hb_seen = __atomic_load_n(&c->hdr()->heartbeat_ns, __ATOMIC_ACQUIRE);
    c->hb_changed_ns = c->last_check_ns;
    return FOVEA_OK;
}

int check_stale(fovea_client* c) {
    const int64_t now = mono_ns();
    const int64_t hb = __atomic_load_n(&c->hdr()->heartbeat_ns, __ATOMIC_ACQUIRE);
    if (hb != c->hb_seen) {
        c->hb_seen = hb;
        c->hb_changed_ns = now;
        return FOVEA_OK;
    }
    if (now - c->hb_changed_ns < int64_t(FOVEA_STALE_MS) * 1'000'000) return FOVEA_OK;
    const int64_t still = (now - c->hb_changed_ns) / 1'000'000;
    c->hb_changed_ns = now; // the next report comes after another FOVEA_STALE_MS
    const uint32_t pid = __atomic_load_n(&c->hdr()->daemon_pid, __ATOMIC_RELAXED);
    return fail(FOVEA_ERR_STALE, "daemon (pid {}) in {} is stale: its heartbeat has not moved for {} ms (stopped or "
                "hung?)", pid, c->runtime_dir, still);
}

uint32_t known_size(uint32_t record_type, uint32_t record_size) {
    const uint32_t known = fovea_record_size(record_type);
    if (!known) return record_size;
    return record_size >= known ? known : 0;
}

uint32_t known_size(const fovea_stream_desc& d) { return known_size(d.record_type, d.record_size); }

void detach(fovea_client* c) {
    unmap_waits(c);
    unguard_mapping(c->guard);
    c->guard = -1;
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
    if (guard_tripped(c->guard)) c->ino = 0; // truncated under us (reads zeros now): map it afresh
    char name[fovea_client::kShmNameCap];
    segment_name(c, name);
    int fd = shm_open(name, O_RDONLY | O_CLOEXEC, 0);
    if (fd < 0) return false; // gone and not back yet: keep the old mapping for now
    struct stat st;
    bool same = fstat(fd, &st) == 0 && st.st_ino == c->ino && size_t(st.st_size) >= c->size;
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
    // The daemon is whoever owns the runtime folder: a socket served by
    // another uid (a fake daemon) is refused. Root is trusted too: with
    // socket activation the peer is the listener's creator, systemd.
    ucred peer{};
    socklen_t len = sizeof peer;
    if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &peer, &len) != 0 || (peer.uid != c->owner && peer.uid != 0)) {
        close(fd);
        return fail(FOVEA_ERR_PROTOCOL, "control socket {} is served by uid {} (pid {}), not by uid {} who owns {}",
                    path, peer.uid, peer.pid, c->owner, c->runtime_dir);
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
