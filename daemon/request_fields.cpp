#include "request_fields.h"

#include <cmath>

#include <fmt/format.h>

namespace fovea::fields {

namespace {
[[noreturn]] void bad(const char* key, const char* must) { throw BadField(fmt::format("\"{}\" must be {}", key, must)); }
} // namespace

std::optional<double> optional_number(const nlohmann::json& req, const char* key) {
    if (!req.contains(key)) return std::nullopt;
    const auto& v = req[key];
    if (!v.is_number()) bad(key, "a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) bad(key, "finite");
    return d;
}

double number(const nlohmann::json& req, const char* key) {
    if (auto v = optional_number(req, key)) return *v;
    bad(key, "a number");
}

int64_t nanoseconds(const nlohmann::json& req, const char* key) {
    const double v = number(req, key);
    // int64_t holds [-2^63, 2^63): a double outside converts undefined.
    if (!(v >= -0x1p63 && v < 0x1p63)) bad(key, "a time in nanoseconds within +-9.2e18");
    return int64_t(v);
}

uint64_t count(const nlohmann::json& req, const char* key, uint64_t fallback) {
    if (!req.contains(key)) return fallback;
    if (!req[key].is_number_unsigned()) bad(key, "a whole number >= 0");
    return req[key].get<uint64_t>();
}

std::string text(const nlohmann::json& req, const char* key, const std::string& fallback) {
    if (!req.contains(key)) return fallback;
    if (!req[key].is_string()) bad(key, "a string");
    return req[key].get<std::string>();
}

bool flag(const nlohmann::json& req, const char* key, bool fallback) {
    if (!req.contains(key)) return fallback;
    if (!req[key].is_boolean()) bad(key, "true or false");
    return req[key].get<bool>();
}

} // namespace fovea::fields
