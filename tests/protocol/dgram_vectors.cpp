// Datagram vectors. 1.0's (dgram_gaze, dgram_head_multi, dgram_subscribe,
// dgram_ack) are as 1.0 wrote them. 1.1's tell one remote client's story
// against a daemon whose streams are the classic seven, then gaze@hmd (7),
// gaze.filtered@hmd (8) and head_pose@hand (9): it lists the streams past the
// classic ones, subscribes to gaze, gaze@hmd and gaze.filtered@hmd, is
// challenged, subscribes again with the cookie, receives gaze@hmd, and syncs
// its clock; it leaves (its unsubscribe carries the cookie), and a malformed
// streams request is refused with its nonce echoed. JSON keys: "header", then per kind "ext" and "records" (DATA),
// "cookie", "body", "stream_ids", "padding", "entries".
#include "dgram_vectors.h"

#include <cstdio>
#include <cstring>
#include <iterator>
#include <string>

#include "fovea_protocol.h"
#include "sample_records.h"
#include "vector_json.h"

using nlohmann::ordered_json;

namespace fovea::vectors {
namespace {

constexpr uint64_t kGeneration = 0x1122334455667788ull;
constexpr uint32_t kHmd = 7, kHmdFiltered = 8, kHand = 9, kStreamTotal = 10;
constexpr uint64_t kSubscribeNonce = 0x9e3779b97f4a7c15ull;
constexpr uint64_t kCookie = 0x3c6ef372fe94f82bull;
constexpr uint64_t kTimeNonce = 0x7c1f2a9d5b3e4806ull;
constexpr uint64_t kStreamsNonce = 0xd1b54a32d192ed03ull;

template <typename T>
ordered_json as_json(const T& v, const std::vector<Field>& fields) {
    return fields_json(reinterpret_cast<const uint8_t*>(&v), fields, 1);
}

// A datagram of header h and body: its JSON is "header" (the fields of h's
// minor), then extra's keys.
void datagram(const VectorWriter& w, const std::string& name, const std::string& what, const fovea_dgram_header& h,
              const Bytes& body, const ordered_json& extra) {
    Bytes b = bytes(h);
    append(b, body);
    ordered_json j;
    j["layout"] = "datagram";
    j["size"] = b.size();
    j["header"] = fields_json(reinterpret_cast<const uint8_t*>(&h), dgram_header_fields(), h.minor);
    for (auto& [k, v] : extra.items()) j[k] = v;
    w.write(name, what, b, j);
}

fovea_dgram_header dgram(uint16_t kind, uint32_t stream, uint16_t rsize, uint16_t count) {
    fovea_dgram_header h{};
    h.magic = FOVEA_DGRAM_MAGIC;
    h.version = FOVEA_PROTOCOL_VERSION;
    h.kind = uint8_t(kind);
    h.stream_id = stream;
    h.record_size = rsize;
    h.count = count;
    h.generation = kGeneration;
    h.dgram_seq = kind == FOVEA_DGRAM_DATA ? 7 : 0;
    h.first_seq = kind == FOVEA_DGRAM_DATA ? 500 : 0;
    return h;
}

void protocol_1_0(const VectorWriter& w) {
    {
        fovea_gaze_sample g = gaze(FOVEA_REC_GAZE);
        ordered_json recs = ordered_json::array();
        recs.push_back(fields_json(reinterpret_cast<const uint8_t*>(&g), fields_of(FOVEA_REC_GAZE)));
        datagram(w, "dgram_gaze", "data datagram with one raw gaze record",
                 dgram(FOVEA_DGRAM_DATA, FOVEA_STREAM_GAZE, sizeof g, 1), bytes(g), {{"records", recs}});
    }
    {
        Bytes body;
        ordered_json recs = ordered_json::array();
        for (int i = 0; i < 3; ++i) {
            fovea_head_pose p = pose(500 + uint64_t(i), 0.125f * float(i + 1));
            auto b = bytes(p);
            append(body, b);
            recs.push_back(fields_json(b.data(), fields_of(FOVEA_REC_HEAD_POSE)));
        }
        datagram(w, "dgram_head_multi", "data datagram with three head-pose records",
                 dgram(FOVEA_DGRAM_DATA, FOVEA_STREAM_HEAD_POSE, sizeof(fovea_head_pose), 3), body,
                 {{"records", recs}});
    }
    {
        fovea_subscribe_body b{};
        b.stream_mask = (1u << FOVEA_STREAM_GAZE) | (1u << FOVEA_STREAM_GAZE_FILTERED);
        b.max_rate_hz = 120;
        b.batch = 4;
        b.lease_ms = 5000;
        b.client_nonce = 0xfeedfacecafebeefull;
        fovea_dgram_header h = dgram(FOVEA_DGRAM_SUBSCRIBE, 0, 0, 0);
        h.generation = 0;
        datagram(w, "dgram_subscribe", "subscribe to raw and filtered gaze at 120 Hz, 4 per datagram", h, bytes(b),
                 {{"body", fields_json(reinterpret_cast<const uint8_t*>(&b), subscribe_fields())}});
    }
    {
        fovea_ack_body b{};
        b.client_nonce = 0xfeedfacecafebeefull;
        b.lease_ms = 5000;
        b.status = FOVEA_DGRAM_OK;
        datagram(w, "dgram_ack", "the daemon's acknowledgement of that subscription",
                 dgram(FOVEA_DGRAM_ACK, 0, 0, 0), bytes(b),
                 {{"body", fields_json(reinterpret_cast<const uint8_t*>(&b), ack_fields())}});
    }
}

// A 1.1 header as daemon and clients make it; generation is the daemon's (0 from clients).
fovea_dgram_header dgram_1_1(uint8_t kind, uint64_t generation) {
    fovea_dgram_header h = fovea_dgram_header_make_1_1(kind);
    h.generation = generation;
    return h;
}

// The 1.1 subscription: the body, fovea_subscribe_ext and the ids, with the
// mask naming the ids below 32 as libfovea sets it.
struct Subscription {
    Bytes bytes;
    ordered_json body, ids;
};

Subscription subscription() {
    const uint32_t ids[] = {FOVEA_STREAM_GAZE, kHmd, kHmdFiltered};
    fovea_subscribe_body b{};
    for (uint32_t id : ids) b.stream_mask |= 1u << id;
    b.max_rate_hz = 250;
    b.batch = 2;
    b.lease_ms = 10000;
    b.client_nonce = kSubscribeNonce;
    const fovea_subscribe_ext ext{uint32_t(std::size(ids)), 0};
    Subscription s{bytes(b), as_json(b, subscribe_fields()), ordered_json::array()};
    append(s.bytes, bytes(ext));
    for (uint32_t id : ids) {
        append(s.bytes, bytes(id));
        s.ids.push_back(id);
    }
    return s;
}

void return_routability(const VectorWriter& w) {
    const Subscription sub = subscription();
    datagram(w, "dgram_subscribe_1_1", "1.1 subscribe by id list to gaze, gaze@hmd (7) and gaze.filtered@hmd (8), "
             "at most 250 Hz, 2 per datagram",
             dgram_1_1(FOVEA_DGRAM_SUBSCRIBE, 0), sub.bytes, {{"body", sub.body}, {"stream_ids", sub.ids}});

    fovea_challenge_body c{kSubscribeNonce, kCookie, 30000, 0};
    datagram(w, "dgram_challenge", "the daemon's challenge to that subscribe from another host: its cookie for 30 s",
             dgram_1_1(FOVEA_DGRAM_CHALLENGE, kGeneration), bytes(c), {{"body", as_json(c, challenge_fields())}});

    const fovea_cookie_body k{kCookie, 0};
    Bytes body = bytes(k);
    append(body, sub.bytes);
    datagram(w, "dgram_subscribe_cookie", "the same subscription again, proven by the challenge's cookie",
             dgram_1_1(FOVEA_DGRAM_SUBSCRIBE_COOKIE, 0), body,
             {{"cookie", as_json(k, cookie_fields())}, {"body", sub.body}, {"stream_ids", sub.ids}});

    datagram(w, "dgram_unsubscribe_cookie", "its unsubscribe from that host, which counts only with the cookie",
             dgram_1_1(FOVEA_DGRAM_UNSUBSCRIBE, 0), bytes(k), {{"cookie", as_json(k, cookie_fields())}});
}

void data_1_1(const VectorWriter& w) {
    fovea_gaze_sample g = gaze(FOVEA_REC_GAZE);
    g.h.device_id = 2; // the hmd's tracker
    g.h.seq = 500;
    fovea_dgram_header h = dgram_1_1(FOVEA_DGRAM_DATA, kGeneration);
    h.stream_id = kHmd;
    h.record_size = sizeof g;
    h.count = 1;
    h.dgram_seq = 7;
    h.first_seq = g.h.seq;
    const fovea_dgram_ext ext{FOVEA_REC_GAZE, 0};
    Bytes body = bytes(ext);
    append(body, bytes(g));
    ordered_json recs = ordered_json::array();
    recs.push_back(as_json(g, fields_of(FOVEA_REC_GAZE)));
    datagram(w, "dgram_gaze_1_1", "1.1 data datagram (48-byte header) with one gaze record of gaze@hmd (stream 7)", h,
             body, {{"ext", as_json(ext, dgram_ext_fields())}, {"records", recs}});
}

void clock_sync(const VectorWriter& w) {
    fovea_time_body t{kTimeNonce, 73254812345678, 0, 0};
    datagram(w, "dgram_time_request", "time request: the client's clock when it sent",
             dgram_1_1(FOVEA_DGRAM_TIME_REQUEST, 0), bytes(t), {{"body", as_json(t, time_fields())}});
    t.t1_daemon_ns = 1234572345678;
    t.t2_daemon_ns = t.t1_daemon_ns + 9250;
    datagram(w, "dgram_time_reply", "the daemon's reply: its clock when the request arrived and 9.25 us later "
             "when the reply left",
             dgram_1_1(FOVEA_DGRAM_TIME_REPLY, kGeneration), bytes(t), {{"body", as_json(t, time_fields())}});
}

fovea_stream_entry entry(const char* name, uint32_t id, uint32_t type, uint32_t flags) {
    fovea_stream_entry e{};
    std::snprintf(e.name, sizeof e.name, "%s", name);
    e.stream_id = id;
    e.record_type = type;
    e.record_size = fovea_record_size(type);
    e.flags = flags;
    return e;
}

void stream_table(const VectorWriter& w) {
    fovea_streams_body q{};
    q.client_nonce = kStreamsNonce;
    q.first = kHmd; // the classic seven are known: ids 0..6, fixed names
    const size_t pad = FOVEA_DGRAM_MAX - FOVEA_STREAMS_REQUEST_LEN(0);
    Bytes body = bytes(q);
    body.resize(body.size() + pad);
    datagram(w, "dgram_streams_request", "streams request from id 7, padded to 1200 bytes (room for 23 entries)",
             dgram_1_1(FOVEA_DGRAM_STREAMS_REQUEST, 0), body,
             {{"body", as_json(q, streams_fields())}, {"padding", pad}});

    const fovea_stream_entry entries[] = {
        entry("gaze@hmd", kHmd, FOVEA_REC_GAZE, FOVEA_STREAM_ACTIVE),
        entry("gaze.filtered@hmd", kHmdFiltered, FOVEA_REC_GAZE_FILTERED, FOVEA_STREAM_ACTIVE),
        entry("head_pose@hand", kHand, FOVEA_REC_HEAD_POSE, 0), // its tracker not running
    };
    fovea_streams_body r = q;
    r.total = kStreamTotal;
    r.count = uint16_t(std::size(entries));
    r.entry_size = sizeof(fovea_stream_entry);
    body = bytes(r);
    ordered_json listed = ordered_json::array();
    for (const fovea_stream_entry& e : entries) {
        append(body, bytes(e));
        listed.push_back(as_json(e, stream_entry_fields()));
    }
    datagram(w, "dgram_streams_reply", "its reply: streams 7..9 of 10, head_pose@hand inactive",
             dgram_1_1(FOVEA_DGRAM_STREAMS_REPLY, kGeneration), body,
             {{"body", as_json(r, streams_fields())}, {"entries", listed}});

    const fovea_ack_body refused{kStreamsNonce, 0, FOVEA_DGRAM_EBADREQUEST};
    datagram(w, "dgram_streams_error", "the daemon's ERROR to a streams request with a short body: status 3 "
             "(malformed), the request's nonce echoed",
             dgram_1_1(FOVEA_DGRAM_ERROR, kGeneration), bytes(refused), {{"body", as_json(refused, ack_fields())}});
}

} // namespace

void write_datagram_vectors(const VectorWriter& w) {
    protocol_1_0(w);
    return_routability(w);
    data_1_1(w);
    clock_sync(w);
    stream_table(w);
}

} // namespace fovea::vectors
