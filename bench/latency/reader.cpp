// One reader process of the latency bench: observes records of the raw gaze
// stream and prints {"n","p50_us","p90_us","p99_us"} of stamp -> observe, the
// CPU it used (share of one core) and, for shm_paced, what its waits did.
#include <time.h>

#include <algorithm>
#include <cmath>

#include <cstdio>
#include <vector>

#include "cpu_time.h"
#include "fovea/fovea.hpp"
#include "fovea_os.h"
#include "latency.h"
#include "paced_stats.h"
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
    fovea_wait_stats paced{};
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
            const auto slice = std::chrono::milliseconds(100);
            fovea_gaze_sample buf[64];
            while (fovea_mono_ns() < end) {
                const bool got = mode == "shm_spin"    ? r.wait_spin(slice)
                                 : mode == "shm_paced" ? r.wait_paced(slice)
                                                       : r.wait(slice);
                if (!got) continue;
                int64_t t = fovea_mono_ns();
                for (const auto& rec : r.read_new(buf))
                    if (++seen > kWarmup) lat.push_back(double(t - rec.h.t_host_ns) * 1e-3);
            }
            if (mode == "shm_paced") paced = r.paced_stats();
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-bench-latency reader (%s): %s\n", mode.c_str(), e.what());
        return 1;
    }
    nlohmann::json out = summary_us(std::move(lat));
    out["cpu"] = std::round(process_cpu_seconds() / seconds * 1000) / 1000; // of one core, over the phase
    if (paced.size) out["paced"] = paced_json(paced);
    std::printf("%s\n", out.dump().c_str());
    return 0;
}

} // namespace fovea::bench
