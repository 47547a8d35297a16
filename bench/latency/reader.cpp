// One reader process of the latency bench: observes records of the raw gaze
// stream and prints {"n","p50_us","p90_us","p99_us"} of stamp -> observe.
#include <time.h>

#include <cstdio>
#include <vector>

#include "fovea/fovea.hpp"
#include "fovea_os.h"
#include "latency.h"
#include "stats.h"

namespace fovea::bench {

namespace {
constexpr size_t kWarmup = 200; // first records include page faults and wake-up of caches
} // namespace

int run_reader(const ReaderOptions& o) {
    const std::string& mode = o.mode;
    const double seconds = o.seconds;
    std::vector<double> lat;
    lat.reserve(size_t(seconds * 20000) + 1024);
    const int64_t end = fovea_mono_ns() + int64_t(seconds * 1e9);
    size_t seen = 0;
    try {
        if (mode == "udp") {
            fovea_udp_options opt{};
            opt.port = uint16_t(o.port);
            opt.stream_mask = 1u << FOVEA_STREAM_GAZE;
            UdpSubscriber u(opt);
            while (fovea_mono_ns() < end) {
                auto b = u.recv(std::chrono::milliseconds(100));
                if (!b) continue;
                int64_t t = fovea_mono_ns();
                for (const auto& rec : b->as<fovea_gaze_sample>())
                    if (++seen > kWarmup) lat.push_back(double(t - rec.h.t_host_ns) * 1e-3);
            }
        } else {
            Client c(o.runtime_dir);
            auto r = c.reader<fovea_gaze_sample>(FOVEA_STREAM_GAZE);
            const bool spin = mode == "shm_spin";
            fovea_gaze_sample buf[64];
            while (fovea_mono_ns() < end) {
                bool got = spin ? r.wait_spin(std::chrono::milliseconds(100)) : r.wait(std::chrono::milliseconds(100));
                if (!got) continue;
                int64_t t = fovea_mono_ns();
                for (const auto& rec : r.read_new(buf))
                    if (++seen > kWarmup) lat.push_back(double(t - rec.h.t_host_ns) * 1e-3);
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-bench-latency reader (%s): %s\n", mode.c_str(), e.what());
        return 1;
    }
    std::printf("%s\n", summary_us(std::move(lat)).dump().c_str());
    return 0;
}

} // namespace fovea::bench
