// fovea-decode: `fovea decode DEVICE [options] < capture` (docs/decode.md).
#include <iostream>

#include "decode.h"

int main(int argc, char** argv) {
    std::ios::sync_with_stdio(false);
    return fovea::decode_main({argv + 1, argv + argc}, std::cin, std::cout, std::cerr);
}
