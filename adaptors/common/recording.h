// fovead's raw-traffic recorder: wrappers that tee every byte chunk or
// datagram, with direction and CLOCK_MONOTONIC time, into a DeviceLogWriter.
// An adaptor whose [[device]] table has `log = "path"` wraps its transport in
// one of these, so the daemon only passes the path through configuration.
#pragma once

#include <memory>

#include "byte_stream.h"
#include "device_log.h"
#include "foundation/clock.h"

namespace fovea {

class RecordingStream final : public ByteStream {
public:
    RecordingStream(std::unique_ptr<ByteStream> inner, DeviceLogWriter& log)
        : inner_(std::move(inner)), log_(log) {}
    size_t read(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override {
        int64_t t = 0;
        size_t n = 0;
        try {
            n = inner_->read(buf, timeout_ms, &t);
        } catch (...) {
            log_.event(mono_ns(), "hangup");
            throw;
        }
        if (n) log_.write(t, LogDir::ToHost, buf.first(n));
        if (t_ns) *t_ns = t;
        return n;
    }
    void write(std::span<const uint8_t> b) override {
        log_.write(mono_ns(), LogDir::ToDevice, b);
        inner_->write(b);
    }
    bool set_rts(bool on) override {
        log_.event(mono_ns(), on ? "rts-on" : "rts-off");
        return inner_->set_rts(on);
    }
    void flush_input() override { inner_->flush_input(); }
    std::string describe() const override { return inner_->describe() + " (recorded)"; }

private:
    std::unique_ptr<ByteStream> inner_;
    DeviceLogWriter& log_;
};

class RecordingLink final : public DatagramLink {
public:
    RecordingLink(std::unique_ptr<DatagramLink> inner, DeviceLogWriter& log)
        : inner_(std::move(inner)), log_(log) {}
    size_t recv(std::span<uint8_t> buf, int timeout_ms, int64_t* t_ns) override {
        int64_t t = 0;
        size_t n = inner_->recv(buf, timeout_ms, &t);
        if (n) log_.write(t, LogDir::ToHost, buf.first(n));
        if (t_ns) *t_ns = t;
        return n;
    }
    void send(std::span<const uint8_t> d) override {
        log_.write(mono_ns(), LogDir::ToDevice, d);
        inner_->send(d);
    }
    std::string describe() const override { return inner_->describe() + " (recorded)"; }

private:
    std::unique_ptr<DatagramLink> inner_;
    DeviceLogWriter& log_;
};

} // namespace fovea
