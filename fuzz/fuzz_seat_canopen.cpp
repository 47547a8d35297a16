// The CANopen seat codec (adaptors/seat/canopen/codec.*): what the host
// decodes from the bus. Bytes 0, 1: the pitch and roll drives' node ids;
// 2, 3: the statusword's homed and e-stop bits (-1..15); then frames, each
// a little-endian identifier (11 bits), a length (0..8) and its data bytes,
// received 1 ms apart. Every frame goes through the parsers and through the
// host's drive feedback (take_frame, seat_status) as the adaptor applies it.
// Checks: what parses encodes back to the same frame; a frame moves at most
// one drive; the seat's flags and fault code follow from the drives.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "canopen/codec.h"
#include "fovea_seat.h"
#include "fuzz_check.h"

using namespace fovea::seat_canopen;

namespace {
bool same(const CanFrame& a, const CanFrame& b) {
    return a.id == b.id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

void check_parsers(const CanFrame& f, const uint8_t (&node)[2]) {
    if (auto s = parse_sdo(f)) {
        FUZZ_CHECK(s->node >= 1 && s->node <= 127);
        const bool reply = f.id > kSdoTx && f.id <= kSdoTx + 127;
        FUZZ_CHECK(s->size >= 0 && s->size <= 4);
        CanFrame g{};
        bool built = true;
        switch (s->kind) {
        case Sdo::Download: built = s->size > 0, g = sdo_download(s->node, s->index, s->sub, s->value, s->size); break;
        case Sdo::UploadReply: built = s->size > 0, g = sdo_upload_reply(s->node, s->index, s->sub, s->value, s->size); break;
        case Sdo::Upload: g = sdo_upload(s->node, s->index, s->sub); break;
        case Sdo::DownloadAck: g = sdo_download_ack(s->node, s->index, s->sub); break;
        case Sdo::Abort: g = sdo_abort(s->node, s->index, s->sub, s->value, reply); break;
        }
        if (built) {
            auto t = parse_sdo(g);
            FUZZ_CHECK(t && t->kind == s->kind && t->node == s->node && t->index == s->index && t->sub == s->sub &&
                       t->value == s->value && t->size == s->size);
        }
    }
    if (auto e = parse_emcy(f)) {
        FUZZ_CHECK(e->node >= 1 && e->node <= 127);
        auto again = parse_emcy(emcy(e->node, e->code, e->error_register));
        FUZZ_CHECK(again && again->node == e->node && again->code == e->code && again->error_register == e->error_register);
    }
    if (auto h = parse_heartbeat(f)) {
        FUZZ_CHECK(h->node >= 1 && h->node <= 127);
        FUZZ_CHECK(same(heartbeat(h->node, h->state), CanFrame{f.id, 1, {uint8_t(h->state)}}) ||
                   (f.data[0] & 0x80)); // the toggle bit is dropped
    }
    for (uint8_t n : node) {
        if (auto p = parse_tpdo1(f, n)) FUZZ_CHECK(same(tpdo1(n, *p), f));
        if (auto p = parse_rpdo1(f, n)) FUZZ_CHECK(same(rpdo1(n, *p), f));
    }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 4) return 0;
    const uint8_t node[2] = {uint8_t(1 + data[0] % 127), uint8_t(1 + data[1] % 127)};
    if (node[0] == node[1]) return 0; // the configuration refuses one drive for both axes
    const int homed_bit = data[2] % 17 - 1, estop_bit = data[3] % 17 - 1;
    DriveFeedback d[2];
    int64_t t = 0;
    for (size_t i = 4; i + 3 <= size;) {
        CanFrame f{};
        f.id = (data[i] | (uint32_t(data[i + 1]) << 8)) & 0x7FF;
        f.len = data[i + 2] % 9;
        i += 3;
        if (i + f.len > size) break;
        std::memcpy(f.data, data + i, f.len);
        i += f.len;
        t += 1'000'000;
        check_parsers(f, node);
        int took = 0;
        for (int k = 0; k < 2; ++k) {
            if (take_frame(d[k], node[k], f, t)) {
                ++took; // only the drive's own TPDO1, EMCY and heartbeat move it
                FUZZ_CHECK(f.id == kTpdo1 + node[k] || f.id == kEmcy + node[k] || f.id == kHeartbeat + node[k]);
            }
        }
        FUZZ_CHECK(took <= 1);
        const SeatStatus st = seat_status(d, homed_bit, estop_bit);
        const bool enabled = d[0].state == State402::OperationEnabled && d[1].state == State402::OperationEnabled;
        FUZZ_CHECK(bool(st.flags & FOVEA_SEAT_ENABLED) == enabled);
        FUZZ_CHECK(st.fault_code == (d[0].emcy ? d[0].emcy : d[1].emcy));
        if (st.fault_code) FUZZ_CHECK(st.flags & FOVEA_SEAT_FAULT);
        FUZZ_CHECK((st.flags & ~uint32_t(FOVEA_SEAT_ENABLED | FOVEA_SEAT_HOMED | FOVEA_SEAT_FAULT | FOVEA_SEAT_LIMIT |
                                         FOVEA_SEAT_ESTOP)) == 0);
        for (const DriveFeedback& k : d) FUZZ_CHECK(decode_statusword(statusword_bits(k.state)) == k.state);
    }
    return 0;
}
