// Small helpers shared by the bench programs: option parsing, timing, and the
// JSON header (date, machine) every bench prints.
#pragma once

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <time.h>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fovea::bench {

// --name value / --name=value / --flag. Unknown options are an error, so a
// typo does not silently run the default configuration.
class Args {
public:
    Args(int argc, char** argv, std::vector<std::string> known) : known_(std::move(known)) {
        for (int i = 1; i < argc; ++i) {
            std::string a = argv[i];
            if (a.rfind("--", 0) != 0) fail("unexpected argument '" + a + "'");
            std::string k = a.substr(2), v;
            const auto eq = k.find('=');
            if (eq != std::string::npos) {
                v = k.substr(eq + 1);
                k = k.substr(0, eq);
            } else if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
                v = argv[++i];
            }
            bool ok = false;
            for (auto& n : known_) ok |= n == k;
            if (!ok) fail("unknown option --" + k);
            kv_.emplace_back(k, v);
        }
    }
    bool has(const std::string& k) const {
        for (auto& [n, v] : kv_) if (n == k) return true;
        return false;
    }
    std::string str(const std::string& k, const std::string& def) const {
        for (auto& [n, v] : kv_) if (n == k) return v;
        return def;
    }
    double num(const std::string& k, double def) const {
        const std::string s = str(k, "");
        if (s.empty()) return def;
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end) fail("--" + k + ": not a number: '" + s + "'");
        return v;
    }

    [[noreturn]] static void fail(const std::string& msg) {
        std::fprintf(stderr, "error: %s\n", msg.c_str());
        std::exit(2);
    }

private:
    std::vector<std::string> known_;
    std::vector<std::pair<std::string, std::string>> kv_;
};

inline double now_ns() {
    return double(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch()).count());
}

// CPU time of this thread: unlike wall time it does not count the time the
// shared host spends running other processes, so per-sample costs stay
// comparable under load (cache interference still shows).
inline double cpu_ns() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

inline double load_average_1min() {
    double l = NAN;
    if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(f, "%lf", &l) != 1) l = NAN;
        std::fclose(f);
    }
    return l;
}

inline nlohmann::json run_info(const char* bench) {
    char date[32];
    std::time_t t = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    utsname u{};
    uname(&u);
    return {{"bench", bench}, {"date", date}, {"machine", std::string(u.machine) + " " + u.sysname + " " + u.release},
            {"load_average_1min", load_average_1min()}, {"timing", "ns_per_sample = thread CPU time"}};
}

inline double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + m, v.end());
    return v[m];
}

inline double percentile(std::vector<double> v, double p) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    const double r = p / 100.0 * double(v.size() - 1);
    const size_t i = size_t(r);
    const double f = r - double(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

} // namespace fovea::bench
