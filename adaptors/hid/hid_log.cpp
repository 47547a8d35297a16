#include "hid_log.h"

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "adaptor.h"
#include "foundation/clock.h"
#include "foundation/hex.h"

namespace fovea::hid {
namespace {

std::string hex(std::span<const uint8_t> b) {
    static const char* k = "0123456789abcdef";
    std::string s;
    for (uint8_t x : b) s += k[x >> 4], s += k[x & 15];
    return s;
}

} // namespace

std::vector<uint8_t> header_bytes(const std::string& path, const LogHeader& h, const std::string& key) {
    const std::string& s = h.fields.at(key);
    auto line = h.field_lines.find(key);
    const std::string where =
        fmt::format("{}:{}: header field {}", path, line == h.field_lines.end() ? 0 : line->second, key);
    if (s.size() % 2) throw std::runtime_error(fmt::format("{}: odd number of hex digits ({})", where, s.size()));
    std::vector<uint8_t> out;
    out.reserve(s.size() / 2);
    for (size_t i = 0; i < s.size(); i += 2) {
        const int hi = hex_digit(s[i]), lo = hex_digit(s[i + 1]);
        if (hi < 0 || lo < 0)
            throw std::runtime_error(fmt::format("{}: '{}' at byte {} is not a hex digit", where, s[hi < 0 ? i : i + 1],
                                                 (hi < 0 ? i : i + 1) + 1));
        out.push_back(uint8_t(hi * 16 + lo));
    }
    return out;
}

RecordingHid::RecordingHid(std::unique_ptr<HidDevice> inner, std::unique_ptr<DeviceLogWriter>* slot,
                           const std::string& path, const std::string& config)
    : inner_(std::move(inner)), path_(path), config_(config), slot_(slot) {
    header_.device = "hid";
    header_.transport = "hid";
    header_.fields["Name"] = "fovead recording";
    if (!config_.empty()) header_.fields["Fovea-Config"] = config_;
}

void RecordingHid::ensure_log() {
    if (*slot_) {
        if (!reopened_) (*slot_)->event(mono_ns(), "reopen");
        reopened_ = true;
        return;
    }
    reopened_ = true;
    header_.mono_start_ns = mono_ns();
    try {
        *slot_ = std::make_unique<DeviceLogWriter>(path_, header_, false);
    } catch (const std::exception& e) {
        throw DeviceError(e.what());
    }
}

std::vector<uint8_t> RecordingHid::report_descriptor() {
    auto d = inner_->report_descriptor();
    header_.fields["HID-Descriptor"] = hex(d);
    return d;
}

size_t RecordingHid::get_feature(uint8_t id, std::span<uint8_t> buf) {
    size_t n = inner_->get_feature(id, buf);
    if (n) header_.fields[fmt::format("HID-Feature-{:02x}", id)] = hex(buf.first(n));
    return n;
}

bool RecordingHid::set_feature(std::span<const uint8_t> r) {
    ensure_log(); // the header is complete once the adaptor sets its mode
    (*slot_)->write(mono_ns(), LogDir::ToDevice, r);
    return inner_->set_feature(r);
}

size_t RecordingHid::read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) {
    ensure_log();
    int64_t t = 0;
    size_t n = 0;
    try {
        n = inner_->read_input(buf, timeout_ms, &t);
    } catch (...) {
        (*slot_)->event(mono_ns(), "hangup");
        throw;
    }
    if (n) (*slot_)->write(t, LogDir::ToHost, buf.first(n));
    if (t_ns) *t_ns = t;
    return n;
}

LogHidDevice::LogHidDevice(const std::string& path) : path_(path), features_(256) {
    DeviceLogReader r(path);
    header_ = r.header();
    if (header_.transport != "hid") throw std::runtime_error(path + ": not a HID log (transport " + header_.transport + ")");
    for (const auto& field : header_.fields) {
        const std::string& k = field.first;
        if (k == "HID-Descriptor") descriptor_ = header_bytes(path, header_, k);
        unsigned id = 0;
        if (std::sscanf(k.c_str(), "HID-Feature-%2x", &id) == 1 && id < 256) features_[id] = header_bytes(path, header_, k);
    }
    if (descriptor_.empty()) throw std::runtime_error(path + ": no HID-Descriptor header");
    size_t bytes = 0;
    while (auto e = r.next()) {
        bytes += e->bytes.size();
        if (bytes > (size_t(64) << 20)) throw std::runtime_error(path + ": too large");
        if (e->dir != LogDir::ToDevice) entries_.push_back(std::move(*e));
    }
}

size_t LogHidDevice::get_feature(uint8_t id, std::span<uint8_t> buf) {
    const auto& f = features_[id];
    size_t n = std::min(f.size(), buf.size());
    std::memcpy(buf.data(), f.data(), n);
    return n;
}

size_t LogHidDevice::read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) {
    if (next_ >= entries_.size()) {
        sleep_for_ns(int64_t(timeout_ms) * 1000000);
        if (t_ns) *t_ns = mono_ns();
        return 0;
    }
    const LogEntry& e = entries_[next_];
    if (!base_) base_ = mono_ns() - e.t_ns;
    int64_t due = base_ + e.t_ns;
    if (due - mono_ns() > int64_t(timeout_ms) * 1000000) {
        sleep_for_ns(int64_t(timeout_ms) * 1000000);
        if (t_ns) *t_ns = mono_ns();
        return 0;
    }
    sleep_until_ns(due);
    ++next_;
    if (t_ns) *t_ns = mono_ns();
    if (e.dir == LogDir::Event) {
        if (e.event() == "hangup") {
            base_ = 0; // the next session's clock starts when the host reopens
            throw DeviceError("hid log: device unplugged (logged hangup)", ENODEV);
        }
        return 0;
    }
    size_t n = std::min(e.bytes.size(), buf.size());
    std::memcpy(buf.data(), e.bytes.data(), n);
    return n;
}

} // namespace fovea::hid
