// A seat driver running on its thread (e2e_util.h's Running), collecting its
// seat.state records, for the seat drivers' end-to-end tests.
#pragma once

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "e2e_util.h"
#include "fovea_seat.h"

namespace fovea::test {

struct Seat {
    // Declared before r, so r's destructor stops the device thread before
    // states goes (the other order was a heap-use-after-free under ASan).
    std::vector<fovea_seat_state> states;
    Running r;
    explicit Seat(const std::string& table)
        : r(sim::make_adaptor(table), [this](sim::JsonSink& sink) {
              sink.on_seat = [this](const fovea_seat_state& s) {
                  std::lock_guard<std::mutex> l(r.m);
                  states.push_back(s);
              };
          }) {}
    void command(DeviceCommand::Op op, double p = 0, double roll = 0, uint64_t seq = 0) {
        DeviceCommand c;
        c.op = op, c.axis_count = 2, c.seq = seq, c.target[0] = p, c.target[1] = roll;
        r.sink.push_command(c);
    }
    void move(double p, double roll, uint64_t seq) { command(DeviceCommand::SetTarget, p, roll, seq); }
    std::vector<fovea_seat_state> snapshot() {
        std::lock_guard<std::mutex> l(r.m);
        return states;
    }
    fovea_seat_state last() {
        std::lock_guard<std::mutex> l(r.m);
        return states.back();
    }
    // Waits up to ms for a record that satisfies f; the first such record
    // (any_record) or the newest record once it does (newest).
    enum Which { any_record, newest };
    template <typename F> std::optional<fovea_seat_state> wait_for(F f, int ms, Which which) {
        for (int i = 0; i < ms / 10; ++i) {
            {
                std::lock_guard<std::mutex> l(r.m);
                if (which == newest) {
                    if (!states.empty() && f(states.back())) return states.back();
                } else {
                    for (const auto& s : states)
                        if (f(s)) return s;
                }
            }
            sleep_ms(10);
        }
        return std::nullopt;
    }
};

} // namespace fovea::test
