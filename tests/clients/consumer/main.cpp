#include <cstdio>
#include <fovea/fovea.hpp>
int main() {
    try {
        fovea::Client c("/nonexistent-fovea-runtime");
    } catch (const fovea::Error& e) {
        std::printf("%s\n", e.what());
        return e.code() == FOVEA_ERR_NO_DAEMON ? 0 : 1;
    }
    return 1;
}
