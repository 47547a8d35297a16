// A shared-memory segment with a hostile layout, read by libfovea the way a
// game reads a daemon's (clients/c/src/client.cpp, reader.cpp, the ring
// algorithm of protocol/fovea_ring.h): the input is the whole segment, put
// where a daemon for a private runtime folder would publish it; fovea_open,
// every stream's reader, fovea_latest and fovea_read_new must refuse it with
// an error or read records that fit the caller's buffer — never crash.
#include <fcntl.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <fovea/fovea.h>

#include "fovea_names.h"
#include "fuzz_check.h"

namespace {
struct Place {
    std::string runtime;
    std::string shm;
    Place() {
        char t[] = "/tmp/fovea-fuzz-seg-XXXXXX";
        FUZZ_CHECK(mkdtemp(t));
        runtime = t;
        char name[FOVEA_SHM_NAME_MAX];
        fovea_shm_name(runtime.c_str(), name);
        shm = name;
    }
};
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static Place* p = new Place;
    int fd = shm_open(p->shm.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    FUZZ_CHECK(fd >= 0);
    for (size_t off = 0; off < size;) {
        ssize_t n = write(fd, data + off, size - off);
        FUZZ_CHECK(n > 0);
        off += size_t(n);
    }
    close(fd);
    fovea_client* c = nullptr;
    if (fovea_open(&c, p->runtime.c_str()) == FOVEA_OK) {
        fovea_shm_header h;
        (void)fovea_header(c, &h);
        const uint32_t n = fovea_stream_count(c);
        for (uint32_t id = 0; id < n && id < 64; ++id) {
            fovea_stream_info info;
            (void)fovea_stream_info_get(c, id, &info);
            fovea_reader* r = nullptr;
            if (fovea_reader_open(c, id, &r) != FOVEA_OK) continue;
            alignas(8) uint8_t rec[1024];
            (void)fovea_latest(r, rec, sizeof rec);
            alignas(8) uint8_t recs[8192];
            size_t got = 0;
            uint64_t lost = 0;
            if (fovea_read_new(r, recs, sizeof recs, &got, &lost) == FOVEA_OK)
                FUZZ_CHECK(got * fovea_reader_record_size(r) <= sizeof recs);
            fovea_reader_close(r);
        }
        fovea_close(c);
    }
    shm_unlink(p->shm.c_str());
    return 0;
}
