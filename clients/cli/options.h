// Tiny option parsing shared by the subcommands (flags and --key value).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "commands.h"

namespace fovea::cli {

// --udp's "HOST" or "HOST:PORT" (port 0 = the default).
inline std::pair<std::string, uint16_t> udp_address(const std::string& v) {
    const auto colon = v.rfind(':');
    if (colon == std::string::npos) return {v, 0};
    const std::string port = v.substr(colon + 1);
    char* end = nullptr;
    const unsigned long n = std::strtoul(port.c_str(), &end, 10);
    if (port.empty() || *end || n > 65535) throw std::invalid_argument("--udp expects HOST[:PORT], got '" + v + "'");
    return {v.substr(0, colon), uint16_t(n)};
}

class Options {
public:
    explicit Options(const Args& a) : a_(a) {}
    bool flag(const std::string& name) const {
        for (const auto& s : a_)
            if (s == name) return true;
        return false;
    }
    std::optional<std::string> value(const std::string& name) const {
        for (size_t i = 0; i + 1 < a_.size(); ++i)
            if (a_[i] == name) return a_[i + 1];
        return std::nullopt;
    }
    double number(const std::string& name, double fallback) const {
        auto v = value(name);
        if (!v) return fallback;
        char* end = nullptr;
        double d = std::strtod(v->c_str(), &end);
        if (end == v->c_str() || *end) throw std::invalid_argument(name + " expects a number, got '" + *v + "'");
        return d;
    }
    // First argument that is neither an option nor an option's value.
    std::optional<std::string> positional(size_t k = 0) const {
        for (size_t i = 0; i < a_.size(); ++i) {
            if (a_[i].rfind("--", 0) == 0) {
                if (i + 1 < a_.size() && a_[i + 1].rfind("--", 0) != 0 && !is_flag(a_[i])) ++i;
                continue;
            }
            if (k-- == 0) return a_[i];
        }
        return std::nullopt;
    }
    std::string runtime_dir() const { return value("--runtime-dir").value_or(""); }

private:
    static bool is_flag(const std::string& s) {
        return s == "--json" || s == "--clear" || s == "--no-apply" || s == "--no-sync" || s == "--fast" ||
               s == "--loop" || s == "--paused" || s == "--keep";
    }
    const Args& a_;
};

} // namespace fovea::cli
