// The seed of fuzz_segment: a real segment as the daemon's own Segment lays
// it out (small rings, a few records in each classic stream and one 1.1
// stream), copied out of /dev/shm. Apart from make_seeds because it links the
// daemon. Usage: make_segment_seed OUT/segment
#include <stdlib.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fovea_names.h"
#include "segment.h"

using namespace fovea;

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_segment_seed OUTDIR\n");
        return 2;
    }
    char t[] = "/tmp/fovea-seed-seg-XXXXXX";
    if (!mkdtemp(t)) return 1;
    std::vector<StreamSpec> streams = classic_streams();
    for (auto& s : streams) s.slot_count = 4;
    streams.push_back({"gaze@hmd", FOVEA_REC_GAZE, sizeof(fovea_gaze_sample), 4});
    {
        Segment seg(t, streams);
        for (StreamId id = 0; id < seg.stream_count(); ++id)
            for (int k = 0; k < 6; ++k) {
                alignas(8) uint8_t rec[1024]{};
                seg.publish(id, rec);
            }
        seg.mark_running();
        char name[FOVEA_SHM_NAME_MAX];
        fovea_shm_name(t, name);
        std::filesystem::create_directories(argv[1]);
        std::ifstream in(std::string("/dev/shm") + name, std::ios::binary);
        std::ofstream(std::string(argv[1]) + "/daemon-layout", std::ios::binary) << in.rdbuf();
    }
    std::filesystem::remove_all(t);
    return 0;
}
