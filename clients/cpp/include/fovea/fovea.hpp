// Header-only C++ wrapper over libfovea's C ABI: RAII handles, exceptions
// carrying the library's message, spans for batches. C++17 or later (game
// engines): under C++20 fovea::span is std::span, under C++17 a minimal one.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#if __cplusplus >= 202002L && __has_include(<span>)
#include <span>
#endif

#include "fovea/fovea.h"

namespace fovea {

#if defined(__cpp_lib_span)
template <typename T>
using span = std::span<T>;
#else
// The part of std::span the wrapper uses.
template <typename T>
class span {
public:
    constexpr span() = default;
    constexpr span(T* p, size_t n) : p_(p), n_(n) {}
    template <size_t N>
    constexpr span(T (&a)[N]) : p_(a), n_(N) {}
    template <typename C, typename = decltype(std::declval<C&>().data())>
    constexpr span(C& c) : p_(c.data()), n_(c.size()) {}
    constexpr T* data() const { return p_; }
    constexpr size_t size() const { return n_; }
    constexpr size_t size_bytes() const { return n_ * sizeof(T); }
    constexpr bool empty() const { return n_ == 0; }
    constexpr T& operator[](size_t i) const { return p_[i]; }
    constexpr T* begin() const { return p_; }
    constexpr T* end() const { return p_ + n_; }
    constexpr span first(size_t n) const { return {p_, n}; }

private:
    T* p_ = nullptr;
    size_t n_ = 0;
};
#endif

class Error : public std::runtime_error {
public:
    Error(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
    int code() const { return code_; }

private:
    int code_;
};

namespace detail {
inline void check(int r) {
    if (r != FOVEA_OK) throw Error(r, std::string(fovea_result_name(r)) + ": " + fovea_last_error());
}
// Returns true for ok, false for timeout, throws otherwise.
inline bool ok_or_timeout(int r) {
    if (r == FOVEA_ERR_TIMEOUT) return false;
    check(r);
    return true;
}
struct ClientDeleter { void operator()(fovea_client* c) const { fovea_close(c); } };
struct ReaderDeleter { void operator()(fovea_reader* r) const { fovea_reader_close(r); } };
struct UdpDeleter { void operator()(fovea_udp* u) const { fovea_udp_close(u); } };
} // namespace detail

// Gaze at time t (CLOCK_MONOTONIC ns) from a gaze.predicted record; nullopt
// when the record cannot say (invalid input, t outside 0..max horizon).
inline std::optional<fovea_gaze_estimate> predict_gaze(const fovea_gaze_prediction& p, int64_t t_ns) {
    fovea_gaze_estimate e;
    return fovea_predict_gaze(&p, t_ns, &e) == FOVEA_OK ? std::optional(e) : std::nullopt;
}

// A cursor on one stream, typed by its record struct (fovea_gaze_sample, ...).
template <typename Record>
class Reader {
public:
    explicit Reader(fovea_reader* r) : r_(r) {
        if (fovea_reader_record_size(r) != sizeof(Record))
            throw Error(FOVEA_ERR_ARGUMENT, "record type does not match the stream");
    }
    std::optional<Record> latest() {
        Record rec;
        int res = fovea_latest(r_.get(), &rec, sizeof rec);
        if (res == FOVEA_ERR_NO_DATA) return std::nullopt;
        detail::check(res);
        return rec;
    }
    // Fills buf with new records, oldest first; returns the filled part.
    span<Record> read_new(span<Record> buf, uint64_t* lost = nullptr) {
        size_t n = 0;
        detail::check(fovea_read_new(r_.get(), buf.data(), buf.size_bytes(), &n, lost));
        return buf.first(n);
    }
    bool wait(std::chrono::milliseconds t) { return detail::ok_or_timeout(fovea_wait(r_.get(), int(t.count()))); }
    bool wait_spin(std::chrono::milliseconds t) {
        return detail::ok_or_timeout(fovea_wait_spin(r_.get(), int(t.count())));
    }
    // fovea_wait_paced: near a spinning reader's latency at a fraction of its CPU.
    bool wait_paced(std::chrono::milliseconds t) {
        return detail::ok_or_timeout(fovea_wait_paced(r_.get(), int(t.count())));
    }
    fovea_wait_stats paced_stats() const {
        fovea_wait_stats st{};
        st.size = sizeof st;
        detail::check(fovea_wait_paced_stats(r_.get(), &st));
        return st;
    }

private:
    std::unique_ptr<fovea_reader, detail::ReaderDeleter> r_;
};

class Client {
public:
    explicit Client(const std::string& runtime_dir = "") {
        fovea_client* c = nullptr;
        detail::check(fovea_open(&c, runtime_dir.empty() ? nullptr : runtime_dir.c_str()));
        c_.reset(c);
    }
    uint64_t generation() const { return fovea_generation(c_.get()); }
    fovea_shm_header header() {
        fovea_shm_header h;
        detail::check(fovea_header(c_.get(), &h));
        return h;
    }
    // Stream id by name: classic ("gaze") or not ("gaze@hmd").
    uint32_t stream(const std::string& name) {
        uint32_t id;
        detail::check(fovea_stream_find(c_.get(), name.c_str(), &id));
        return id;
    }
    // Every stream of the daemon, in id order.
    std::vector<fovea_stream_info> streams() {
        std::vector<fovea_stream_info> out(fovea_stream_count(c_.get()));
        for (uint32_t i = 0; i < out.size(); ++i) {
            out[i].size = sizeof(fovea_stream_info);
            detail::check(fovea_stream_info_get(c_.get(), i, &out[i]));
        }
        return out;
    }
    void subscribe(uint32_t stream) { detail::check(fovea_subscribe(c_.get(), stream)); }
    void unsubscribe(uint32_t stream) { detail::check(fovea_unsubscribe(c_.get(), stream)); }
    template <typename Record>
    Reader<Record> reader(uint32_t stream) {
        fovea_reader* r = nullptr;
        detail::check(fovea_reader_open(c_.get(), stream, &r));
        return Reader<Record>(r);
    }
    template <typename Record>
    Reader<Record> reader(const std::string& name) {
        return reader<Record>(stream(name));
    }
    // One JSON request line -> the JSON answer. Throws on {"ok":false,...}.
    std::string control(const std::string& request) {
        std::vector<char> buf(1 << 20);
        detail::check(fovea_control(c_.get(), request.c_str(), buf.data(), buf.size()));
        return buf.data();
    }
    fovea_client* get() { return c_.get(); }

private:
    std::unique_ptr<fovea_client, detail::ClientDeleter> c_;
};

// The daemon's streams over UDP (fovea_udp_streams), for a client on another
// host; in id order. host empty = 127.0.0.1, port 0 = the default;
// *generation (if given): the daemon generation the ids belong to.
inline std::vector<fovea_stream_info> udp_streams(const std::string& host = "", uint16_t port = 0,
                                                  uint64_t* generation = nullptr) {
    fovea_udp_query q{};
    q.size = sizeof q;
    q.host = host.empty() ? nullptr : host.c_str();
    q.port = port;
    size_t total = 0;
    std::vector<fovea_stream_info> out(FOVEA_WAIT_SLOTS);
    detail::check(fovea_udp_streams(&q, out.data(), sizeof(fovea_stream_info), out.size(), &total));
    if (total > out.size()) { // a daemon of a later minor with more streams than this one's limit
        out.resize(total);
        detail::check(fovea_udp_streams(&q, out.data(), sizeof(fovea_stream_info), out.size(), &total));
    }
    out.resize(std::min(total, out.size()));
    if (generation) *generation = q.generation;
    return out;
}

// A UDP subscription; records of all subscribed streams arrive in one queue.
class UdpSubscriber {
public:
    explicit UdpSubscriber(const fovea_udp_options& opt) {
        fovea_udp* u = nullptr;
        detail::check(fovea_udp_open(&u, &opt));
        u_.reset(u);
    }
    // Any streams, by id (cfg.stream_ids is overwritten with ids).
    UdpSubscriber(fovea_udp_config cfg, const std::vector<uint32_t>& ids) {
        cfg.stream_ids = ids.data();
        cfg.stream_id_count = ids.size();
        open(cfg);
    }
    // Any streams, by name ("gaze", "gaze@hmd"): looked up in the daemon's
    // stream table over UDP, again after a daemon restart (cfg's stream
    // fields are overwritten). A named function: a braced id list would
    // otherwise be ambiguous with the constructor above.
    static UdpSubscriber by_name(fovea_udp_config cfg, const std::vector<std::string>& names) {
        std::vector<const char*> p;
        for (const auto& n : names) p.push_back(n.c_str());
        cfg.stream_ids = nullptr;
        cfg.stream_id_count = 0;
        cfg.stream_names = p.data();
        cfg.stream_name_count = p.size();
        return UdpSubscriber(cfg);
    }
    struct Batch {
        uint32_t stream = 0;
        size_t count = 0;
        const uint8_t* data = nullptr; // count records of the stream's record size
        template <typename Record>
        span<const Record> as() const {
            return {reinterpret_cast<const Record*>(data), count};
        }
    };
    // Next datagram's records, or nullopt on timeout.
    std::optional<Batch> recv(std::chrono::milliseconds t) {
        Batch b;
        int r = fovea_udp_recv(u_.get(), buf_, sizeof buf_, &b.stream, &b.count, &lost_, int(t.count()));
        if (!detail::ok_or_timeout(r)) return std::nullopt;
        b.data = buf_;
        return b;
    }
    uint64_t lost() const { return lost_; }
    uint64_t generation() const { return fovea_udp_generation(u_.get()); }
    fovea_udp* get() { return u_.get(); }

private:
    explicit UdpSubscriber(fovea_udp_config cfg) { open(cfg); }
    void open(fovea_udp_config& cfg) {
        cfg.size = sizeof cfg;
        fovea_udp* u = nullptr;
        detail::check(fovea_udp_open_config(&u, &cfg));
        u_.reset(u);
    }
    std::unique_ptr<fovea_udp, detail::UdpDeleter> u_;
    alignas(8) uint8_t buf_[FOVEA_DGRAM_MAX];
    uint64_t lost_ = 0;
};

// Commands to devices (actuators) over the binary command socket. A refused
// command is not an exception: the reply says why (status, error, reason).
class Commander {
public:
    explicit Commander(const std::string& runtime_dir = "") {
        fovea_commander* c = nullptr;
        detail::check(fovea_command_open(&c, runtime_dir.empty() ? nullptr : runtime_dir.c_str()));
        c_.reset(c);
    }
    fovea_command_reply send(const std::string& device, uint16_t op, const std::vector<double>& target = {}) {
        fovea_command_reply r{};
        int res = fovea_command_send(c_.get(), device.c_str(), op, target.data(), uint32_t(target.size()), &r);
        if (res != FOVEA_ERR_DAEMON) detail::check(res);
        return r;
    }
    fovea_command_reply set_target(const std::string& device, const std::vector<double>& target) {
        return send(device, FOVEA_CMD_SET_TARGET, target);
    }
    fovea_command_reply stop(const std::string& device) { return send(device, FOVEA_CMD_STOP); }
    fovea_command_reply neutral(const std::string& device) { return send(device, FOVEA_CMD_NEUTRAL); }

    // The motion seat (docs/seat.md): the lease is this Commander's
    // connection; keep sending within the seat's watchdog (acquire() again is
    // a keepalive) or the seat returns to neutral.
    fovea_command_reply acquire(const std::string& seat) { return send(seat, FOVEA_CMD_ACQUIRE); }
    fovea_command_reply release(const std::string& seat) { return send(seat, FOVEA_CMD_RELEASE); }
    fovea_command_reply move(const std::string& seat, double pitch_deg, double roll_deg) {
        return send(seat, FOVEA_CMD_SET_TARGET, {pitch_deg, roll_deg});
    }
    // peak_accel_dps2 / duration_s 0: as fast as the envelope allows.
    fovea_command_reply burst(const std::string& seat, double pitch_deg, double roll_deg, double peak_accel_dps2 = 0,
                              double duration_s = 0) {
        return send(seat, FOVEA_CMD_BURST, {pitch_deg, roll_deg, peak_accel_dps2, duration_s});
    }
    // Specific force m/s^2 (x fwd, y left, z up), angular velocity rad/s.
    fovea_command_reply cue(const std::string& seat, const std::array<double, 3>& specific_force,
                            const std::array<double, 3>& angular_velocity = {0, 0, 0}) {
        return send(seat, FOVEA_CMD_CUE, {specific_force[0], specific_force[1], specific_force[2],
                                          angular_velocity[0], angular_velocity[1], angular_velocity[2]});
    }

private:
    struct Deleter { void operator()(fovea_commander* c) const { fovea_command_close(c); } };
    std::unique_ptr<fovea_commander, Deleter> c_;
};

// Maps the daemon's timestamps to this host's clock (fovea_clock_sync):
// run() now and then (every few seconds), to_local() per record.
class ClockSync {
public:
    // cfg.size is set here; cfg.clock = nullptr maps to CLOCK_MONOTONIC.
    explicit ClockSync(fovea_clock_config cfg = {}) {
        cfg.size = sizeof cfg;
        fovea_clock_sync* s = nullptr;
        detail::check(fovea_clock_sync_open(&s, &cfg));
        s_.reset(s);
    }
    // One run of exchanges; the updated estimate.
    fovea_clock_estimate run() {
        fovea_clock_estimate e{};
        e.size = sizeof e;
        detail::check(fovea_clock_sync_run(s_.get(), &e));
        est_ = e;
        return e;
    }
    const fovea_clock_estimate& estimate() const { return est_; }
    int64_t to_local(int64_t t_daemon_ns) const { return fovea_clock_to_local(&est_, t_daemon_ns); }
    int64_t to_daemon(int64_t t_local_ns) const { return fovea_clock_to_daemon(&est_, t_local_ns); }
    int64_t bound(int64_t t_daemon_ns) const { return fovea_clock_bound(&est_, t_daemon_ns); }
    int64_t now() const { return fovea_clock_sync_now(s_.get()); }

private:
    struct Deleter { void operator()(fovea_clock_sync* s) const { fovea_clock_sync_close(s); } };
    std::unique_ptr<fovea_clock_sync, Deleter> s_;
    fovea_clock_estimate est_{};
};

} // namespace fovea
