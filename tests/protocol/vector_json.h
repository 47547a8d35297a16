// Reading and writing struct fields as JSON values for the protocol vectors.
// Floats are float32 values written exactly; NaN is the string "nan".
#pragma once

#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "record_fields.h"

namespace fovea::vectors {

inline nlohmann::json field_json(const uint8_t* p, const Field& f) {
    const uint8_t* q = p + f.offset;
    switch (f.kind) {
    case Kind::U8: return uint32_t(*q);
    case Kind::U16: { uint16_t v; std::memcpy(&v, q, 2); return v; }
    case Kind::U32: { uint32_t v; std::memcpy(&v, q, 4); return v; }
    case Kind::U64: { uint64_t v; std::memcpy(&v, q, 8); return v; }
    case Kind::I64: { int64_t v; std::memcpy(&v, q, 8); return v; }
    case Kind::F32: {
        float v;
        std::memcpy(&v, q, 4);
        if (std::isnan(v)) return "nan";
        return double(v);
    }
    case Kind::Chars: return std::string(reinterpret_cast<const char*>(q), strnlen(reinterpret_cast<const char*>(q), f.len));
    }
    return nullptr;
}

// The fields a writer of protocol 1.minor knows (a 1.0 vector lists only 1.0's).
inline nlohmann::ordered_json fields_json(const uint8_t* p, const std::vector<Field>& fs, int minor = 0) {
    nlohmann::ordered_json j;
    for (const Field& f : fs)
        if (f.since <= minor) j[f.name] = field_json(p, f);
    return j;
}

} // namespace fovea::vectors
