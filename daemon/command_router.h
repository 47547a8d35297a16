// The typed command path's daemon half: a command for a device by name is
// checked against what the device declared (role, axes, limits), against
// the peer's role and against the device's current controller, then queued
// for the device's thread. Every command gets one answer: accepted, clamped
// (target moved into the limits) or refused with a reason; a refused
// command changes nothing. JSON (control socket) and binary (command socket)
// requests land here alike. Main thread only.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "access.h"
#include "device_runner.h"
#include "fovea_command.h"

namespace fovea {

class SeatService;

class CommandRouter {
public:
    CommandRouter(std::vector<std::unique_ptr<DeviceRunner>>& devices, const Access& access)
        : devices_(devices), access_(&access) {}
    void set_access(const Access& a) { access_ = &a; }
    // A controller silent this long loses a (non-seat) actuator to the next
    // operator's command; 0 = it keeps it until release or disconnect.
    void set_controller_idle_ns(int64_t ns) { idle_ns_ = ns; }
    // Seats' commands go through their envelope and lease (seat/seat_service.h).
    void set_seats(SeatService* s) { seats_ = s; }

    // session: the connection's id (control or command socket), for control
    // ownership. who: the peer, for the refusal naming the controller.
    fovea_command_reply execute(const fovea_command& c, const Peer& peer, uint64_t session);
    // {"cmd":"actuator","device":N,"op":"set_target"|"stop"|"neutral"|"release","target":[..]}
    // Seats also take "acquire", "burst" ({"target":[pitch,roll],"peak_accel":..,"duration":..})
    // and "cue" ({"specific_force":[x,y,z],"angular_velocity":[x,y,z]}).
    nlohmann::json actuator_json(const nlohmann::json& req, const Peer& peer, uint64_t session);
    // {"cmd":"device","name":N,"send":LINE} / {...,"receive":true}: a device's
    // own text command channel (SMI calibration), on the same queue.
    nlohmann::json text_json(const nlohmann::json& req);

    // The connection went away: an actuator it controlled holds where it is.
    void session_closed(uint64_t session);
    // A reload replaced the devices: nobody controls the new ones.
    void devices_replaced() { owners_.clear(); }

private:
    struct Owner {
        uint64_t session;
        std::string who;
        int64_t last_ns; // its last command
    };
    DeviceRunner* find(std::string_view name) const;
    // actuator_json and text_json, throwing fields::BadField for a bad field.
    nlohmann::json actuator_fields(const nlohmann::json& req, const Peer& peer, uint64_t session);
    nlohmann::json text_fields(const nlohmann::json& req);
    static fovea_command_reply refuse(const fovea_command& c, uint32_t error, std::string reason);

    std::vector<std::unique_ptr<DeviceRunner>>& devices_;
    const Access* access_;
    SeatService* seats_ = nullptr;
    int64_t idle_ns_ = 0;
    std::map<std::string, Owner, std::less<>> owners_; // actuator name -> controller
};

const char* command_status_name(uint32_t status);
const char* command_error_name(uint32_t error);
const char* command_op_name(uint32_t op);

} // namespace fovea
