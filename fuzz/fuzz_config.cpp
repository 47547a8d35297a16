// fovead's TOML configuration (daemon/config.cpp, device_set.cpp and every
// driver's option parsing, as --check-config and a reload run them): any
// text is refused with a ConfigError naming what was wrong, or accepted as a
// configuration whose numbers are finite and whose device names are valid.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "config.h"
#include "device_set.h"
#include "fuzz_check.h"

using namespace fovea;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        DaemonConfig cfg = parse_config(text, "fuzz.toml");
        FUZZ_CHECK(std::isfinite(cfg.screen.width_px) && cfg.screen.width_px >= 1);
        FUZZ_CHECK(std::isfinite(cfg.filter.mincutoff_hz) && std::isfinite(cfg.events.delay_ms));
        for (const DeviceEntry& d : cfg.devices) FUZZ_CHECK(valid_device_name(d.name));
        DevicePlan plan = build_devices(cfg);
        FUZZ_CHECK(std::isfinite(plan.eye_rate_hz) && plan.eye_rate_hz >= 0);
        for (const auto& r : plan.derived) FUZZ_CHECK(std::isfinite(r.rate_hz));
    } catch (const ConfigError& e) {
        FUZZ_CHECK(e.what()[0] != 0);
    }
    return 0;
}
