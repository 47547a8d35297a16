// Where each object of a vector's JSON lies in its bytes, worked out from the
// JSON and the protocol's struct sizes alone (never from the .bin): the vector
// tests check the bytes against these sections and rebuild the bytes from them.
#pragma once

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fovea_protocol.h"
#include "record_fields.h"

namespace fovea::vectors {

struct Section {
    std::string what;           // for messages: "header", "records[1]", "stream_ids[0]"...
    size_t offset;
    size_t size;                // bytes of the struct there
    std::vector<Field> fields;
    nlohmann::json want;        // field name -> value
};

struct Sections {
    size_t header_size = 0;     // datagrams: where the body starts
    size_t end = 0;             // bytes the JSON describes, padding included
    std::vector<Section> parts;
};

namespace detail {

inline void add(Sections& s, std::string what, size_t offset, size_t size, std::vector<Field> fields,
                nlohmann::json want) {
    s.parts.push_back({std::move(what), offset, size, std::move(fields), std::move(want)});
    s.end = std::max(s.end, offset + size);
}

inline std::vector<Field> u32_field(const char* name) { return {{name, 0, Kind::U32}}; }

// SUBSCRIBE's body at `at` (a SUBSCRIBE_COOKIE's after its cookie); from 1.1
// on, fovea_subscribe_ext and the id list after it.
inline void subscription(Sections& s, const nlohmann::json& j, size_t at, uint32_t minor) {
    add(s, "body", at, sizeof(fovea_subscribe_body), subscribe_fields(), j.at("body"));
    if (minor == 0) return;
    at += sizeof(fovea_subscribe_body);
    const auto& ids = j.at("stream_ids");
    add(s, "subscribe_ext", at, sizeof(fovea_subscribe_ext), u32_field("id_count"), {{"id_count", ids.size()}});
    at += sizeof(fovea_subscribe_ext);
    for (size_t i = 0; i < ids.size(); ++i)
        add(s, "stream_ids[" + std::to_string(i) + "]", at + 4 * i, 4, u32_field("id"), {{"id", ids[i]}});
}

} // namespace detail

// A datagram vector: "header", then by kind "ext" and "records", "cookie",
// "body" (with "stream_ids"), "padding", "entries" (docs/protocol.md §7).
inline Sections datagram_sections(const nlohmann::json& j) {
    using detail::add;
    Sections s;
    const auto& hj = j.at("header");
    const uint32_t minor = hj.value("minor", 0u), words = hj.value("header_words", 0u);
    s.header_size = words ? 8u * words : sizeof(fovea_dgram_header);
    add(s, "header", 0, sizeof(fovea_dgram_header), dgram_header_fields(), hj);
    const size_t at = s.header_size;
    switch (hj.at("kind").get<uint32_t>()) {
    case FOVEA_DGRAM_DATA: {
        uint32_t type = fovea_stream_record_type(hj.at("stream_id"));
        if (minor > 0) {
            add(s, "ext", sizeof(fovea_dgram_header), sizeof(fovea_dgram_ext), dgram_ext_fields(), j.at("ext"));
            type = j.at("ext").at("record_type");
        }
        const size_t rsize = hj.at("record_size");
        const auto& recs = j.at("records");
        if (recs.size() != hj.at("count").get<size_t>())
            throw std::invalid_argument("records lists " + std::to_string(recs.size()) + ", the header counts " +
                                        hj["count"].dump());
        for (size_t i = 0; i < recs.size(); ++i)
            add(s, "records[" + std::to_string(i) + "]", at + i * rsize, rsize, fields_of(type), recs[i]);
        break;
    }
    case FOVEA_DGRAM_SUBSCRIBE: detail::subscription(s, j, at, minor); break;
    case FOVEA_DGRAM_SUBSCRIBE_COOKIE:
        add(s, "cookie", at, sizeof(fovea_cookie_body), cookie_fields(), j.at("cookie"));
        detail::subscription(s, j, at + sizeof(fovea_cookie_body), minor);
        break;
    case FOVEA_DGRAM_ACK:
    case FOVEA_DGRAM_ERROR: add(s, "body", at, sizeof(fovea_ack_body), ack_fields(), j.at("body")); break;
    case FOVEA_DGRAM_UNSUBSCRIBE: // 1.1 from another host: the cookie as the whole body (§5.1)
        if (j.contains("cookie")) add(s, "cookie", at, sizeof(fovea_cookie_body), cookie_fields(), j.at("cookie"));
        break;
    case FOVEA_DGRAM_CHALLENGE:
        add(s, "body", at, sizeof(fovea_challenge_body), challenge_fields(), j.at("body"));
        break;
    case FOVEA_DGRAM_TIME_REQUEST:
    case FOVEA_DGRAM_TIME_REPLY: add(s, "body", at, sizeof(fovea_time_body), time_fields(), j.at("body")); break;
    case FOVEA_DGRAM_STREAMS_REQUEST:
        add(s, "body", at, sizeof(fovea_streams_body), streams_fields(), j.at("body"));
        s.end += j.at("padding").get<size_t>();
        break;
    case FOVEA_DGRAM_STREAMS_REPLY: {
        const auto& body = j.at("body");
        add(s, "body", at, sizeof(fovea_streams_body), streams_fields(), body);
        const size_t step = body.at("entry_size");
        const auto& entries = j.at("entries");
        if (entries.size() != body.at("count").get<size_t>())
            throw std::invalid_argument("entries lists " + std::to_string(entries.size()) + ", the body counts " +
                                        body["count"].dump());
        for (size_t i = 0; i < entries.size(); ++i)
            add(s, "entries[" + std::to_string(i) + "]", at + sizeof(fovea_streams_body) + i * step, step,
                stream_entry_fields(), entries[i]);
        break;
    }
    default: throw std::invalid_argument("no sections for datagram kind " + hj["kind"].dump());
    }
    return s;
}

// Any vector: a record or shm header is one section of its "fields".
inline Sections vector_sections(const nlohmann::json& j) {
    const std::string layout = j.at("layout");
    if (layout == "datagram") return datagram_sections(j);
    Sections s;
    if (layout == "record") {
        const uint32_t type = j.at("record_type");
        detail::add(s, "record", 0, fovea_record_size(type), fields_of(type), j.at("fields"));
    } else if (layout == "shm_header") {
        const uint32_t streams = j.at("fields").at("stream_count");
        detail::add(s, "shm", 0, sizeof(fovea_shm_header), shm_header_fields(streams), j.at("fields"));
    } else {
        throw std::invalid_argument("unknown layout " + layout);
    }
    return s;
}

} // namespace fovea::vectors
