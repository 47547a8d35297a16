// hidraw through hidapi (Debian's libhidapi-hidraw0). hidapi 0.13 has no
// hid_get_report_descriptor, so the descriptor comes from sysfs, which is
// what hidapi's own hidraw backend reads too.
#include <hidapi/hidapi.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "adaptor.h"
#include "hid_device.h"
#include "foundation/clock.h"

namespace fovea::hid {
namespace {

std::string narrow(const wchar_t* w) {
    std::string s;
    for (; w && *w; ++w) s += *w < 128 ? char(*w) : '?';
    return s;
}

class Hidraw final : public HidDevice {
public:
    explicit Hidraw(const std::string& path) : path_(path) {
        if (hid_init() != 0) throw DeviceError("hidapi: hid_init failed");
        dev_ = hid_open_path(path.c_str());
        if (!dev_) throw DeviceError(fmt::format("{}: cannot open HID device", path), ENODEV);
    }
    ~Hidraw() override {
        if (dev_) hid_close(dev_);
    }
    std::vector<uint8_t> report_descriptor() override {
        std::string node = path_.substr(path_.find_last_of('/') + 1);
        std::ifstream f("/sys/class/hidraw/" + node + "/device/report_descriptor", std::ios::binary);
        if (!f) throw DeviceError(fmt::format("{}: cannot read the report descriptor from sysfs", path_));
        return {std::istreambuf_iterator<char>(f), {}};
    }
    size_t read_input(std::span<uint8_t> buf, int timeout_ms, int64_t* t) override {
        int n = hid_read_timeout(dev_, buf.data(), buf.size(), timeout_ms);
        if (t) *t = mono_ns();
        if (n < 0) throw DeviceError(fmt::format("{}: read failed (device gone?)", path_), ENODEV);
        return size_t(n);
    }
    size_t get_feature(uint8_t id, std::span<uint8_t> buf) override {
        if (buf.empty()) return 0;
        buf[0] = id;
        int n = hid_get_feature_report(dev_, buf.data(), buf.size());
        return n < 0 ? 0 : size_t(n);
    }
    bool set_feature(std::span<const uint8_t> r) override {
        return hid_send_feature_report(dev_, r.data(), r.size()) >= 0;
    }
    std::string describe() const override { return "hidraw " + path_; }

private:
    std::string path_;
    hid_device* dev_ = nullptr;
};

} // namespace

std::vector<HidInfo> enumerate_trackers() {
    std::vector<HidInfo> out;
    if (hid_init() != 0) return out;
    hid_device_info* list = hid_enumerate(0, 0);
    for (hid_device_info* d = list; d; d = d->next)
        if (d->usage_page == 0x12)
            out.push_back({d->path, d->vendor_id, d->product_id, d->usage_page, d->usage, narrow(d->product_string)});
    hid_free_enumeration(list);
    return out;
}

std::unique_ptr<HidDevice> open_hidraw(const std::string& path) { return std::make_unique<Hidraw>(path); }

} // namespace fovea::hid
