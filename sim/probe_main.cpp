// fovea-probe: `fovea probe DEVICE ...`, capabilities claimed vs delivered.
#include <iostream>

#include "probe.h"

int main(int argc, char** argv) {
    return fovea::sim::probe_main({argv + 1, argv + argc}, std::cout, std::cerr);
}
