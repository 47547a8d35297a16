#include "config.h"

#include <arpa/inet.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "adaptor.h"
#include "foundation/escape.h"

namespace fovea {
namespace {

const toml::table* subtable(const toml::table& root, const std::string& file, std::string_view key) {
    const toml::node* n = root.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) config_fail(file, n, key, "expected a table");
    return n->as_table();
}

void parse_daemon(const toml::table& t, const std::string& f, DaemonTable& d) {
    reject_unknown_keys(t, f, {"cpu_wake_latency_us", "controller_idle_s"}, "[daemon]");
    d.controller_idle_s = get_or<double>(t, f, "controller_idle_s", d.controller_idle_s, 0.0, 86400.0);
    if (t.contains("cpu_wake_latency_us"))
        d.cpu_wake_latency_us =
            get_or<int32_t>(t, f, "cpu_wake_latency_us", 0, 0, DaemonTable::kMaxCpuWakeLatencyUs);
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
    reject_unknown_keys(t, f, {"enabled", "bind", "port", "max_subscribers", "max_per_host"}, "[udp]");
    u.enabled = get_or<bool>(t, f, "enabled", u.enabled);
    u.bind = get_or<std::string>(t, f, "bind", u.bind);
    // Checked here, where fovead and --check-config both pass, so no file
    // passes the check that the daemon then refuses (IPv6 is not served).
    in_addr a{};
    if (inet_pton(AF_INET, u.bind.c_str(), &a) != 1)
        config_fail(f, t.get("bind"), "bind",
                    fmt::format("udp bind address \"{}\" is not an IPv4 address", escape_control(u.bind)));
    u.port = uint16_t(get_or<int64_t>(t, f, "port", u.port, 0, 65535));
    u.max_subscribers = uint32_t(get_or<int64_t>(t, f, "max_subscribers", u.max_subscribers, 1, 1024));
    u.max_per_host = uint32_t(get_or<int64_t>(t, f, "max_per_host", u.max_per_host, 1, 1024));
}

void parse_shm(const toml::table& t, const std::string& f, ShmConfig& c) {
    reject_unknown_keys(t, f, {"unannounced_wake_us"}, "[shm]");
    c.unannounced_wake_us = get_or<int64_t>(t, f, "unannounced_wake_us", c.unannounced_wake_us, 0, 1'000'000);
}

std::string one_of(const toml::table& t, const std::string& f, std::string_view key, std::string fallback,
                   std::initializer_list<std::string_view> allowed) {
    std::string v = get_or<std::string>(t, f, key, fallback);
    for (auto a : allowed)
        if (v == a) return v;
    std::string list;
    for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    config_fail(f, t.get(key), key, fmt::format("\"{}\" is not one of {}", v, list));
}

void get_vec3(const toml::table& t, const std::string& f, std::string_view key, double out[3]) {
    const toml::node* n = t.get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) config_fail(f, n, key, "expected [x, y, z] in metres");
    for (size_t i = 0; i < 3; ++i) {
        double v = finite_number(f, &(*a)[i], key);
        if (std::fabs(v) > 10) config_fail(f, n, key, "expected 3 numbers within 10 m");
        out[i] = v;
    }
}

void parse_filter(const toml::table& t, const std::string& f, FilterConfig& c) {
    reject_unknown_keys(t, f, {"kind", "mincutoff_hz", "beta_per_deg", "dcutoff_hz", "moving_average_n", "kalman_q",
                               "kalman_r"}, "[filter]");
    c.kind = one_of(t, f, "kind", c.kind, {"one_euro", "moving_average", "kalman", "stampe", "none"});
    c.mincutoff_hz = get_or<double>(t, f, "mincutoff_hz", c.mincutoff_hz, 1e-3, 1000.0);
    c.beta_per_deg = get_or<double>(t, f, "beta_per_deg", c.beta_per_deg, 0.0, 1000.0);
    c.dcutoff_hz = get_or<double>(t, f, "dcutoff_hz", c.dcutoff_hz, 1e-3, 1000.0);
    c.moving_average_n = get_or<int>(t, f, "moving_average_n", c.moving_average_n, 1, 256);
    c.kalman_q = get_or<double>(t, f, "kalman_q", c.kalman_q, 1e-6, 1e9);
    c.kalman_r = get_or<double>(t, f, "kalman_r", c.kalman_r, 1e-9, 1e3);
}

void parse_vergence(const toml::table& t, const std::string& f, VergenceConfig& c) {
    reject_unknown_keys(t, f, {"method", "ipd_m", "tracker_offset_m", "eyes_in_sensor_m", "transmitter", "seat_pivot_m"},
                        "[vergence]");
    c.transmitter = one_of(t, f, "transmitter", c.transmitter, {"room", "seat"});
    get_vec3(t, f, "seat_pivot_m", c.seat_pivot_m);
    c.method = one_of(t, f, "method", c.method, {"filtered", "ray_midpoint", "screen_disparity"});
    c.ipd_m = get_or<double>(t, f, "ipd_m", c.ipd_m, 0.0, 0.1);
    get_vec3(t, f, "tracker_offset_m", c.tracker_offset_m);
    get_vec3(t, f, "eyes_in_sensor_m", c.eyes_in_sensor_m);
}

void parse_events(const toml::table& t, const std::string& f, EventsConfig& c) {
    reject_unknown_keys(t, f, {"eye", "stimulus", "delay_ms", "metrics_window_s", "metrics_update_hz"}, "[events]");
    c.eye = one_of(t, f, "eye", c.eye, {"average", "left", "right"});
    c.stimulus = one_of(t, f, "stimulus", c.stimulus, {"still", "moving"});
    c.delay_ms = get_or<double>(t, f, "delay_ms", c.delay_ms, 20.0, 500.0);
    c.metrics_window_s = get_or<double>(t, f, "metrics_window_s", c.metrics_window_s, 1.0, 600.0);
    c.metrics_update_hz = get_or<double>(t, f, "metrics_update_hz", c.metrics_update_hz, 0.1, 100.0);
}

void parse_access(const toml::table& t, const std::string& f, AccessConfig& a) {
    reject_unknown_keys(t, f, {"reader_groups", "operator_groups"}, "[access]");
    a.configured = true;
    for (auto [key, out] : {std::pair{"reader_groups", &a.reader_groups}, {"operator_groups", &a.operator_groups}}) {
        const toml::node* n = t.get(key);
        if (!n) continue;
        const toml::array* arr = n->as_array();
        if (!arr) config_fail(f, n, key, "expected an array of group names");
        out->clear();
        for (const toml::node& e : *arr) {
            auto v = e.value_exact<std::string>();
            if (!v || v->empty() || v->size() > 64) config_fail(f, &e, key, "expected an array of group names");
            out->push_back(*v);
        }
    }
}

// The daemon's own keys of a [[device]] table, removed so the driver (which
// rejects keys it does not know) never sees them.
void take_daemon_keys(toml::table& t, const std::string& f, DeviceEntry& d) {
    if (const toml::node* n = t.get("primary")) {
        auto v = n->value_exact<bool>();
        if (!v) config_fail(f, n, "primary", "expected true or false");
        d.primary = *v;
        d.primary_at = n->source();
    }
    if (const toml::node* n = t.get("derived")) {
        const toml::array* arr = n->as_array();
        if (!arr) config_fail(f, n, "derived", "expected an array of stream kinds, e.g. [\"gaze.filtered\"]");
        std::set<std::string> seen;
        for (const toml::node& e : *arr) {
            auto v = e.value_exact<std::string>();
            if (!v || (*v != "gaze.filtered" && *v != "gaze.3d" && *v != "events" && *v != "metrics" &&
                       *v != "gaze.predicted" && *v != "head.world"))
                config_fail(f, &e, "derived",
                            "each entry is one of \"gaze.filtered\", \"gaze.3d\", \"events\", \"metrics\", "
                            "\"gaze.predicted\" (eye sources), \"head.world\" (head sources)");
            if (!seen.insert(*v).second) config_fail(f, &e, "derived", fmt::format("\"{}\" given twice", *v));
            d.derived.push_back(*v);
        }
        d.derived_at = n->source();
    }
    if (const toml::node* n = t.get("seat")) {
        if (!n->is_table()) config_fail(f, n, "seat", "expected a table [device.seat] (the seat's envelope)");
        d.seat = std::make_shared<toml::table>(*n->as_table());
    }
    // The driver, which rejects keys it does not know, never sees these.
    t.erase("seat");
    t.erase("primary");
    t.erase("derived");
}

void parse_devices(toml::table& root, const std::string& f, DaemonConfig& cfg) {
    toml::node* n = root.get("device");
    if (!n) return;
    toml::array* arr = n->as_array();
    if (!arr) config_fail(f, n, "device", "expected [[device]] tables");
    std::set<std::string> names;
    for (toml::node& e : *arr) {
        toml::table* t = e.as_table();
        if (!t) config_fail(f, &e, "device", "expected a [[device]] table");
        DeviceEntry d;
        d.table = t;
        take_daemon_keys(*t, f, d);
        d.driver = get_or<std::string>(*t, f, "driver", "");
        if (d.driver.empty()) config_fail(f, &e, "driver", "every [[device]] needs a driver");
        if (!find_driver(d.driver)) {
            std::string known;
            for (const Driver& k : drivers()) known += (known.empty() ? "" : ", ") + std::string(k.name);
            config_fail(f, t->get("driver"), "driver",
                        fmt::format("unknown driver \"{}\" (known: {})", d.driver, known));
        }
        d.name = get_or<std::string>(*t, f, "name", d.driver + std::to_string(cfg.devices.size()));
        if (!valid_device_name(d.name))
            config_fail(f, t->get("name"), "name",
                        fmt::format("\"{}\": device names are 1 to 31 letters, digits, '_', '-' or '.'",
                                    escape_control(d.name)));
        if (!names.insert(d.name).second)
            config_fail(f, t->get("name"), "name", fmt::format("duplicate device name \"{}\"", d.name));
        cfg.devices.push_back(d);
    }
}

} // namespace

// Names reach log lines, stream names (KIND@NAME) and JSON: nothing that
// could forge a line, hide in a terminal or split a stream name.
bool valid_device_name(std::string_view name) {
    if (name.empty() || name.size() > 31) return false;
    for (char c : name)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
              c == '.'))
            return false;
    return true;
}

DaemonConfig parse_config(std::string_view text, const std::string& source) {
    std::shared_ptr<toml::table> root;
    try {
        root = std::make_shared<toml::table>(toml::parse(text, source));
    } catch (const toml::parse_error& e) {
        throw ConfigError(fmt::format("{}: {}", where(source, e.source()), e.description()));
    }
    DaemonConfig cfg = parse_config_table(std::move(root), source);
    cfg.text = text;
    return cfg;
}

DaemonConfig parse_config_table(std::shared_ptr<toml::table> parsed, const std::string& source) {
    DaemonConfig cfg;
    cfg.source = source;
    cfg.root = std::move(parsed);
    toml::table& root = *cfg.root;
    reject_unknown_keys(root, source, {"daemon", "screen", "udp", "shm", "filter", "vergence", "events", "access", "device"},
                        "the top level");
    if (auto* d = subtable(root, source, "daemon")) parse_daemon(*d, source, cfg.daemon);
    if (auto* s = subtable(root, source, "screen")) parse_screen(*s, source, cfg.screen);
    if (auto* u = subtable(root, source, "udp")) parse_udp(*u, source, cfg.udp);
    if (auto* m = subtable(root, source, "shm")) parse_shm(*m, source, cfg.shm);
    if (auto* fl = subtable(root, source, "filter")) parse_filter(*fl, source, cfg.filter);
    if (auto* v = subtable(root, source, "vergence")) parse_vergence(*v, source, cfg.vergence);
    if (auto* e = subtable(root, source, "events")) parse_events(*e, source, cfg.events);
    if (auto* a = subtable(root, source, "access")) parse_access(*a, source, cfg.access);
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
