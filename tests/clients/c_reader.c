/* A separate C client process for the end-to-end tests, written in C11
 * against fovea.h alone: proves the ABI is usable from C. It subscribes to
 * filtered gaze and prints one line per record read, over shm or UDP:
 *   STREAM SEQ SOURCE_SEQ LX LY RX RY LOST
 * usage: c_reader shm RUNTIME_DIR COUNT | c_reader udp PORT COUNT */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fovea/fovea.h"

static void print_gaze(const char *stream, const fovea_gaze_sample *g, unsigned long long lost)
{
    printf("%s %llu %llu %.6f %.6f %.6f %.6f %llu\n", stream, (unsigned long long)g->h.seq,
           (unsigned long long)g->source_seq, g->eye[0].x_norm, g->eye[0].y_norm, g->eye[1].x_norm,
           g->eye[1].y_norm, lost);
}

static int run_shm(const char *runtime, int count)
{
    fovea_client *c;
    fovea_reader *raw, *filt;
    if (fovea_open(&c, runtime) != FOVEA_OK) {
        fprintf(stderr, "c_reader: %s\n", fovea_last_error());
        return 1;
    }
    if (fovea_subscribe(c, FOVEA_STREAM_GAZE_FILTERED) != FOVEA_OK ||
        fovea_reader_open(c, FOVEA_STREAM_GAZE, &raw) != FOVEA_OK ||
        fovea_reader_open(c, FOVEA_STREAM_GAZE_FILTERED, &filt) != FOVEA_OK) {
        fprintf(stderr, "c_reader: %s\n", fovea_last_error());
        return 1;
    }
    int got_raw = 0, got_filt = 0;
    uint64_t lost = 0;
    fovea_gaze_sample buf[64];
    while (got_raw < count || got_filt < count) {
        if (fovea_wait(raw, 2000) != FOVEA_OK) {
            fprintf(stderr, "c_reader: %s\n", fovea_last_error());
            return 1;
        }
        size_t n = 0, i;
        fovea_read_new(raw, buf, sizeof buf, &n, &lost);
        for (i = 0; i < n && got_raw < count; ++i, ++got_raw) print_gaze("gaze", &buf[i], lost);
        fovea_read_new(filt, buf, sizeof buf, &n, &lost);
        for (i = 0; i < n && got_filt < count; ++i, ++got_filt) print_gaze("gaze.filtered", &buf[i], lost);
    }
    fovea_reader_close(raw);
    fovea_reader_close(filt);
    fovea_close(c);
    return 0;
}

static int run_udp(int port, int count)
{
    fovea_udp_options o;
    fovea_udp *u;
    memset(&o, 0, sizeof o);
    o.port = (uint16_t)port;
    o.stream_mask = (1u << FOVEA_STREAM_GAZE) | (1u << FOVEA_STREAM_GAZE_FILTERED);
    if (fovea_udp_open(&u, &o) != FOVEA_OK) {
        fprintf(stderr, "c_reader: %s\n", fovea_last_error());
        return 1;
    }
    int got = 0;
    uint64_t lost = 0;
    fovea_gaze_sample buf[8];
    while (got < 2 * count) {
        uint32_t stream;
        size_t n = 0, i;
        if (fovea_udp_recv(u, buf, sizeof buf, &stream, &n, &lost, 2000) != FOVEA_OK) {
            fprintf(stderr, "c_reader: %s\n", fovea_last_error());
            return 1;
        }
        for (i = 0; i < n; ++i, ++got)
            print_gaze(stream == FOVEA_STREAM_GAZE ? "gaze" : "gaze.filtered", &buf[i], lost);
    }
    fovea_udp_close(u);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: c_reader shm RUNTIME_DIR COUNT | c_reader udp PORT COUNT\n");
        return 2;
    }
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (!strcmp(argv[1], "shm")) return run_shm(argv[2], atoi(argv[3]));
    if (!strcmp(argv[1], "udp")) return run_udp(atoi(argv[2]), atoi(argv[3]));
    return 2;
}
