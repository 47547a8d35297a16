// The fields of a control request (JSON from a client: untrusted). Each
// reader throws BadField naming the key and what it must be, for a field of
// the wrong type or range, so no request is answered with a JSON library's
// message naming no key, and no value reaches an undefined cast.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace fovea::fields {

struct BadField : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};

// A finite number; required.
double number(const nlohmann::json& req, const char* key);
// A finite number, or nullopt when the key is absent.
std::optional<double> optional_number(const nlohmann::json& req, const char* key);
// A time in nanoseconds: a finite number that fits int64_t; required.
int64_t nanoseconds(const nlohmann::json& req, const char* key);
// An unsigned integer, or fallback when the key is absent.
uint64_t count(const nlohmann::json& req, const char* key, uint64_t fallback);
// A string, or fallback when the key is absent.
std::string text(const nlohmann::json& req, const char* key, const std::string& fallback);
// true or false, or fallback when the key is absent.
bool flag(const nlohmann::json& req, const char* key, bool fallback);

} // namespace fovea::fields
