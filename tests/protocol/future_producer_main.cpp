// fovea-test-future-producer: the "1.7" producer of future_producer.h as a
// program, so the Python client's tests read the very same bytes.
//   segment DIR          write the segment of runtime folder DIR, print "ready",
//                        keep it until stdin closes, then unlink it
//   publish DIR ID SEQ   publish record SEQ of stream ID into it
//   datagrams OUT        write data_hmd.bin (3 gaze@hmd records from seq 10),
//                        data_unknown.bin, ack.bin (nonce 42), unknown_kind.bin
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "future_producer.h"

namespace fu = fovea::future;

namespace {
void save(const std::string& path, const std::vector<uint8_t>& b) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
} // namespace

int main(int argc, char** argv) {
    try {
        std::string mode = argc > 1 ? argv[1] : "";
        if (mode == "segment" && argc == 3) {
            fu::write_segment(argv[2]);
            std::printf("ready\n");
            std::fflush(stdout);
            while (std::fgetc(stdin) != EOF) {
            }
            fu::unlink_segment(argv[2]);
            return 0;
        }
        if (mode == "publish" && argc == 5) {
            fu::publish(argv[2], uint32_t(std::atoi(argv[3])), uint64_t(std::atoll(argv[4])));
            return 0;
        }
        if (mode == "datagrams" && argc == 3) {
            std::string out = argv[2];
            save(out + "/data_hmd.bin", fu::data_dgram(fu::kHmd, 0, 10, 3));
            save(out + "/data_unknown.bin", fu::data_dgram(fu::kSeat, 0, 0, 1));
            save(out + "/ack.bin", fu::ack_dgram(42, 1000));
            save(out + "/unknown_kind.bin", fu::unknown_kind_dgram());
            return 0;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fovea-test-future-producer: %s\n", e.what());
        return 1;
    }
    std::fprintf(stderr, "usage: fovea-test-future-producer segment DIR | publish DIR ID SEQ | datagrams OUT\n");
    return 2;
}
