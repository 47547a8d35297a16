#include "device_set.h"

namespace fovea {

std::vector<BuiltDevice> build_devices(const DaemonConfig& cfg) {
    std::vector<BuiltDevice> out;
    const DeviceEntry* eye = nullptr;
    const DeviceEntry* head = nullptr;
    uint16_t id = 1;
    for (const DeviceEntry& d : cfg.devices) {
        DeviceConfig dc;
        dc.name = d.name;
        dc.driver = d.driver;
        dc.device_id = id;
        dc.table = d.table;
        dc.source = cfg.source;
        dc.screen = cfg.screen;
        auto adaptor = find_driver(d.driver)->create(dc);
        const bool is_head = adaptor->capabilities().flags & FOVEA_CAP_HEAD_POSE;
        const DeviceEntry*& slot = is_head ? head : eye;
        if (slot)
            config_fail(cfg.source, d.table, "device",
                        fmt::format("\"{}\" and \"{}\" are both {} sources; protocol v1 streams one of each "
                                    "per daemon (run a second fovead with its own --runtime-dir)",
                                    slot->name, d.name, is_head ? "head" : "eye"));
        slot = &d;
        out.push_back({&d, id++, std::move(adaptor)});
    }
    return out;
}

} // namespace fovea
