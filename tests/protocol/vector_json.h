// Reading and writing struct fields as JSON values for the protocol vectors.
// Floats are float32 values written exactly; NaN is the string "nan".
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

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

// The inverse of field_json: writes v as field f at p (a Chars field takes a
// string shorter than the array, which keeps its NUL).
inline void field_put(uint8_t* p, const Field& f, const nlohmann::json& v) {
    uint8_t* q = p + f.offset;
    auto put = [q](auto x) { std::memcpy(q, &x, sizeof x); };
    switch (f.kind) {
    case Kind::U8: *q = v.get<uint8_t>(); break;
    case Kind::U16: put(v.get<uint16_t>()); break;
    case Kind::U32: put(v.get<uint32_t>()); break;
    case Kind::U64: put(v.get<uint64_t>()); break;
    case Kind::I64: put(v.get<int64_t>()); break;
    case Kind::F32: put(v == "nan" ? std::numeric_limits<float>::quiet_NaN() : float(v.get<double>())); break;
    case Kind::Chars: {
        const std::string s = v.get<std::string>();
        if (s.size() >= f.len) throw std::invalid_argument(f.name + ": \"" + s + "\" does not fit " + std::to_string(f.len));
        std::memcpy(q, s.data(), s.size());
        break;
    }
    }
}

// The fields a writer of protocol 1.minor knows (a 1.0 vector lists only 1.0's).
inline nlohmann::ordered_json fields_json(const uint8_t* p, const std::vector<Field>& fs, int minor = 0) {
    nlohmann::ordered_json j;
    for (const Field& f : fs)
        if (f.since <= minor) j[f.name] = field_json(p, f);
    return j;
}

} // namespace fovea::vectors
