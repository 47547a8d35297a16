// Mouse adaptor: reads struct input_event records from /dev/input/eventN
// (or any fd that carries them: tests use a FIFO, the seam for a machine
// without /dev/input). Asks the kernel for CLOCK_MONOTONIC event times
// (EVIOCSCLOCKID) and the absolute-axis ranges (EVIOCGABS); both ioctls are
// optional (a FIFO refuses them). One sample per SYN_REPORT, on both eyes.
// EOF or a read error (ENODEV on unplug) throws DeviceError.
#include "mouse.h"

#include <fcntl.h>
#include <linux/input.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "adaptor_util.h"
#include "mouse/codec.h"

namespace fovea {
namespace {

struct MouseOptions {
    std::string path;
    double gain = 1.0;
    int abs_max_x = 0, abs_max_y = 0; // fallback ranges when EVIOCGABS is refused
    int timeout_ms = 0;               // 0 = a resting mouse is not a lost device
    bool grab = false;
};

MouseOptions parse(const DeviceConfig& cfg) {
    const toml::table& t = *cfg.table;
    const std::string& f = cfg.source;
    reject_unknown_keys(t, f, {"name", "driver", "path", "gain", "abs_max_x", "abs_max_y", "timeout_ms", "grab"},
                        "a mouse [[device]]");
    MouseOptions o;
    o.path = get_or<std::string>(t, f, "path", "");
    if (o.path.empty()) config_fail(f, &t, "path", "mouse needs an evdev path, e.g. /dev/input/event3");
    o.gain = get_or<double>(t, f, "gain", 1.0, 0.01, 100.0);
    o.abs_max_x = get_or<int>(t, f, "abs_max_x", 0, 0, 1 << 30);
    o.abs_max_y = get_or<int>(t, f, "abs_max_y", 0, 0, 1 << 30);
    o.timeout_ms = get_or<int>(t, f, "timeout_ms", 0, 0, 3600000);
    o.grab = get_or<bool>(t, f, "grab", false);
    return o;
}

class Mouse final : public Adaptor {
public:
    Mouse(const DeviceConfig& cfg, MouseOptions o) : cfg_(cfg), o_(std::move(o)) {}
    ~Mouse() override { close(); }

    Capabilities capabilities() const override {
        Capabilities c;
        c.flags = FOVEA_CAP_GAZE | FOVEA_CAP_DEVICE_TIME;
        c.roles = {kRoleEye};
        c.nominal_rate_hz = 125; // typical USB mouse polling
        c.model = "mouse pointer as gaze (" + o_.path + ")";
        return c;
    }

    void open() override {
        close();
        fd_ = ::open(o_.path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd_ < 0) throw DeviceError(fmt::format("{}: cannot open: {}", o_.path, std::strerror(errno)), errno);
        int clk = CLOCK_MONOTONIC;
        monotonic_ = ioctl(fd_, EVIOCSCLOCKID, &clk) == 0;
        mouse::AbsRange ax{0, o_.abs_max_x}, ay{0, o_.abs_max_y};
        input_absinfo ai{};
        if (ioctl(fd_, EVIOCGABS(ABS_X), &ai) == 0) ax = {ai.minimum, ai.maximum};
        if (ioctl(fd_, EVIOCGABS(ABS_Y), &ai) == 0) ay = {ai.minimum, ai.maximum};
        if (o_.grab) (void)ioctl(fd_, EVIOCGRAB, 1);
        dec_ = std::make_unique<mouse::Decoder>(cfg_.screen.width_px, cfg_.screen.height_px, ax, ay, o_.gain);
    }

    void run(SampleSink& sink, const std::atomic<bool>& stop) override {
        if (fd_ < 0) throw DeviceError("mouse: run() before open()");
        sink.status(FOVEA_DEV_STREAMING, 0, "streaming");
        uint8_t buf[64 * sizeof(input_event)];
        int64_t last = mono_ns();
        uint64_t k = 0;
        while (!stop.load(std::memory_order_relaxed)) {
            pollfd p{fd_, POLLIN, 0};
            int r = ::poll(&p, 1, 50);
            int64_t now = mono_ns();
            if (r > 0) {
                ssize_t n = ::read(fd_, buf, sizeof buf);
                if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR))
                    throw DeviceError(fmt::format("{}: {}", o_.path, n == 0 ? "EOF (device gone)" : std::strerror(errno)),
                                      n == 0 ? EPIPE : errno);
                if (n > 0) {
                    last = now;
                    dec_->feed({buf, size_t(n)}, [&](const mouse::Pointer& ptr) {
                        fovea_gaze_sample s = blank_gaze(cfg_.device_id);
                        s.h.t_host_ns = now;
                        s.h.t_device_ns = monotonic_ ? ptr.t_event_ns : FOVEA_TIME_NONE;
                        s.source_seq = k++;
                        for (fovea_eye& e : s.eye) {
                            e.x_px = float(ptr.x_px), e.y_px = float(ptr.y_px);
                            e.x_norm = float(ptr.x_px / cfg_.screen.width_px);
                            e.y_norm = float(ptr.y_px / cfg_.screen.height_px);
                            e.valid = FOVEA_EYE_GAZE;
                        }
                        sink.gaze(s);
                    });
                }
            }
            if (o_.timeout_ms > 0 && now - last > int64_t(o_.timeout_ms) * 1000000)
                throw DeviceError(fmt::format("{}: no event for {} ms", o_.path, o_.timeout_ms), ETIMEDOUT);
        }
    }

    void close() noexcept override {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }

private:
    DeviceConfig cfg_;
    MouseOptions o_;
    int fd_ = -1;
    bool monotonic_ = false;
    std::unique_ptr<mouse::Decoder> dec_;
};

} // namespace

std::unique_ptr<Adaptor> make_mouse(const DeviceConfig& cfg) { return std::make_unique<Mouse>(cfg, parse(cfg)); }

} // namespace fovea
