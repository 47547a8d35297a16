#include "config.h"

#include <fstream>
#include <set>
#include <sstream>

#include "adaptor.h"

namespace fovea {
namespace {

const toml::table* subtable(const toml::table& root, const std::string& file, std::string_view key) {
    const toml::node* n = root.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) config_fail(file, n, key, "expected a table");
    return n->as_table();
}

void parse_screen(const toml::table& t, const std::string& f, Screen& s) {
    reject_unknown_keys(t, f, {"width_px", "height_px", "width_m", "height_m", "distance_m"}, "[screen]");
    s.width_px = get_or<double>(t, f, "width_px", s.width_px, 1.0, 100000.0);
    s.height_px = get_or<double>(t, f, "height_px", s.height_px, 1.0, 100000.0);
    s.width_m = get_or<double>(t, f, "width_m", s.width_m, 0.01, 100.0);
    s.height_m = get_or<double>(t, f, "height_m", s.height_m, 0.01, 100.0);
    s.distance_m = get_or<double>(t, f, "distance_m", s.distance_m, 0.01, 100.0);
}

void parse_udp(const toml::table& t, const std::string& f, UdpConfig& u) {
    reject_unknown_keys(t, f, {"enabled", "bind", "port", "max_subscribers"}, "[udp]");
    u.enabled = get_or<bool>(t, f, "enabled", u.enabled);
    u.bind = get_or<std::string>(t, f, "bind", u.bind);
    u.port = uint16_t(get_or<int64_t>(t, f, "port", u.port, 0, 65535));
    u.max_subscribers = uint32_t(get_or<int64_t>(t, f, "max_subscribers", u.max_subscribers, 1, 1024));
}

void parse_filter(const toml::table& t, const std::string& f, FilterConfig& c) {
    reject_unknown_keys(t, f, {"mincutoff_hz", "beta_per_deg", "dcutoff_hz"}, "[filter]");
    c.mincutoff_hz = get_or<double>(t, f, "mincutoff_hz", c.mincutoff_hz, 1e-3, 1000.0);
    c.beta_per_deg = get_or<double>(t, f, "beta_per_deg", c.beta_per_deg, 0.0, 1000.0);
    c.dcutoff_hz = get_or<double>(t, f, "dcutoff_hz", c.dcutoff_hz, 1e-3, 1000.0);
}

void parse_devices(const toml::table& root, const std::string& f, DaemonConfig& cfg) {
    const toml::node* n = root.get("device");
    if (!n) return;
    const toml::array* arr = n->as_array();
    if (!arr) config_fail(f, n, "device", "expected [[device]] tables");
    std::set<std::string> names;
    for (const toml::node& e : *arr) {
        const toml::table* t = e.as_table();
        if (!t) config_fail(f, &e, "device", "expected a [[device]] table");
        DeviceEntry d;
        d.table = t;
        d.driver = get_or<std::string>(*t, f, "driver", "");
        if (d.driver.empty()) config_fail(f, &e, "driver", "every [[device]] needs a driver");
        if (!find_driver(d.driver)) {
            std::string known;
            for (const Driver& k : drivers()) known += (known.empty() ? "" : ", ") + std::string(k.name);
            config_fail(f, t->get("driver"), "driver",
                        fmt::format("unknown driver \"{}\" (known: {})", d.driver, known));
        }
        d.name = get_or<std::string>(*t, f, "name", d.driver + std::to_string(cfg.devices.size()));
        if (d.name.empty() || d.name.size() >= 32)
            config_fail(f, t->get("name"), "name", "device names are 1 to 31 characters");
        if (!names.insert(d.name).second)
            config_fail(f, t->get("name"), "name", fmt::format("duplicate device name \"{}\"", d.name));
        cfg.devices.push_back(d);
    }
}

} // namespace

DaemonConfig parse_config(std::string_view text, const std::string& source) {
    DaemonConfig cfg;
    cfg.source = source;
    try {
        cfg.root = std::make_shared<toml::table>(toml::parse(text, source));
    } catch (const toml::parse_error& e) {
        throw ConfigError(fmt::format("{}: {}", where(source, e.source()), e.description()));
    }
    const toml::table& root = *cfg.root;
    reject_unknown_keys(root, source, {"screen", "udp", "filter", "device"}, "the top level");
    if (auto* s = subtable(root, source, "screen")) parse_screen(*s, source, cfg.screen);
    if (auto* u = subtable(root, source, "udp")) parse_udp(*u, source, cfg.udp);
    if (auto* fl = subtable(root, source, "filter")) parse_filter(*fl, source, cfg.filter);
    parse_devices(root, source, cfg);
    if (cfg.devices.empty()) {
        // No devices configured: the synthetic tracker, so a bare fovead shows gaze.
        static const char* kDefault = "[[device]]\nname = \"synthetic\"\ndriver = \"synthetic\"\n";
        auto extra = std::make_shared<toml::table>(toml::parse(std::string_view(kDefault), std::string("<built-in default device>")));
        for (auto&& [k, v] : *extra) cfg.root->insert_or_assign(k, v);
        parse_devices(*cfg.root, source, cfg);
    }
    return cfg;
}

DaemonConfig load_config(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ConfigError(fmt::format("{}: cannot open configuration file", path));
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_config(ss.str(), path);
}

} // namespace fovea
