// Typed access to TOML tables that fails with the file, line and key at fault.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace fovea {

// A configuration error; what() reads "FILE:LINE:COL: key 'K': problem".
// at is where in the file the fault lies (empty when unknown): `fovead
// --check-config` removes the node there and parses again to list every error.
class ConfigError : public std::runtime_error {
public:
    explicit ConfigError(const std::string& what, toml::source_position at = {})
        : std::runtime_error(what), at_(at) {}
    const toml::source_position& at() const { return at_; }

private:
    toml::source_position at_;
};

inline std::string where(const std::string& file, const toml::source_region& r) {
    if (!r.begin) return file;
    return fmt::format("{}:{}:{}", file, r.begin.line, r.begin.column);
}

[[noreturn]] inline void config_fail(const std::string& file, const toml::node* n,
                                     std::string_view key, std::string_view problem) {
    throw ConfigError(fmt::format("{}: key '{}': {}", n ? where(file, n->source()) : file, key,
                                  problem),
                      n ? n->source().begin : toml::source_position{});
}

// A TOML number (integers accepted) that is finite. TOML spells nan and inf,
// and NaN passes every `v < lo || v > hi` range check (rate_hz = nan ran a
// device loop flat out), so every number read from a configuration comes here.
inline double finite_number(const std::string& file, const toml::node* n, std::string_view key) {
    auto d = n->value<double>();
    if (!d) config_fail(file, n, key, "expected a number");
    if (!std::isfinite(*d)) config_fail(file, n, key, fmt::format("{} is not a finite number", *d));
    return *d;
}

// Reads an optional value of type T at key, with bounds for numbers. Integers
// are accepted where a float is asked for.
template <typename T>
T get_or(const toml::table& t, const std::string& file, std::string_view key, T fallback,
         std::optional<T> lo = std::nullopt, std::optional<T> hi = std::nullopt) {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    T v{};
    if constexpr (std::is_same_v<T, bool>) {
        auto b = n->value_exact<bool>();
        if (!b) config_fail(file, n, key, "expected true or false");
        v = *b;
    } else if constexpr (std::is_floating_point_v<T>) {
        v = static_cast<T>(finite_number(file, n, key));
    } else if constexpr (std::is_integral_v<T>) {
        auto i = n->value_exact<int64_t>();
        if (!i) config_fail(file, n, key, "expected an integer");
        v = static_cast<T>(*i);
        if (static_cast<int64_t>(v) != *i) config_fail(file, n, key, "integer out of range");
    } else {
        auto s = n->value_exact<std::string>();
        if (!s) config_fail(file, n, key, "expected a string");
        v = *s;
    }
    if constexpr (!std::is_same_v<T, bool> && !std::is_same_v<T, std::string>) {
        if ((lo && v < *lo) || (hi && v > *hi))
            config_fail(file, n, key,
                        fmt::format("{} is out of range [{}, {}]", v, lo ? *lo : v, hi ? *hi : v));
    }
    return v;
}

// Rejects keys of t that are not in allowed (catches typos like "rat = 500").
inline void reject_unknown_keys(const toml::table& t, const std::string& file,
                                std::initializer_list<std::string_view> allowed,
                                std::string_view context) {
    for (auto&& [k, node] : t) {
        (void)node;
        bool ok = false;
        for (auto a : allowed) ok = ok || a == k.str();
        if (!ok)
            throw ConfigError(fmt::format("{}: key '{}': unknown key in {}",
                                          where(file, k.source()), k.str(), context),
                              k.source().begin);
    }
}

} // namespace fovea
