// The driver table: every device kind fovead can own. One line per driver.
#include <algorithm>

#include "adaptor.h"
#include "fob/fob.h"
#include "hid/hid.h"
#include "iscan/iscan.h"
#include "mouse/mouse.h"
#include "smi/smi.h"
#include "synthetic/synthetic.h"
#include "synthetic_actuator/synthetic_actuator.h"

namespace fovea {

static const Driver kDrivers[] = {
    {"synthetic", "artificial gaze path: constant, random scanpath, scripted, binocular",
     &make_synthetic},
    {"synthetic_actuator", "simulated 1..8 axis actuator with limits and a rate limit (the command path's truth)",
     &make_synthetic_actuator},
    {"iscan", "ISCAN eye tracker, binary serial output (44 44 + configured words)", &make_iscan},
    {"smi", "SMI iView X Remote Command Language over UDP", &make_smi},
    {"fob", "Ascension Flock of Birds head tracker, RS-232 host protocol", &make_fob},
    {"hid", "USB HID eye tracker (usage page 0x12, HUTRR74) through hidraw", &make_hid},
    {"mouse", "mouse pointer as gaze, from evdev (seed 000's mouse-simulated tracker)", &make_mouse},
};

std::span<const Driver> drivers() { return kDrivers; }

const Driver* find_driver(std::string_view name) {
    auto it = std::find_if(std::begin(kDrivers), std::end(kDrivers),
                           [&](const Driver& d) { return d.name == name; });
    return it == std::end(kDrivers) ? nullptr : &*it;
}

} // namespace fovea
