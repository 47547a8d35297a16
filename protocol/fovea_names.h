/*
 * Names of the daemon's rendezvous points, derived from its runtime folder
 * (part of the protocol: every client language computes the same names).
 *   shared memory: "/fovea." + 16 lowercase hex digits of FNV-1a-64 over the
 *                  runtime folder's absolute path (no trailing slash)
 *   control socket: RUNTIME/control        lock file: RUNTIME/fovead.lock
 */
#ifndef FOVEA_NAMES_H
#define FOVEA_NAMES_H

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FOVEA_CONTROL_SOCKET "control"
#define FOVEA_LOCK_FILE "fovead.lock"
#define FOVEA_SHM_NAME_MAX 32

static inline uint64_t fovea_fnv1a64(const char *s)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (; *s; ++s) {
        h ^= (uint8_t)*s;
        h *= 0x100000001b3ull;
    }
    return h;
}

/* out must hold FOVEA_SHM_NAME_MAX bytes; runtime_dir must be absolute. */
static inline void fovea_shm_name(const char *runtime_dir, char *out)
{
    char dir[4096];
    size_t n = strlen(runtime_dir);
    if (n >= sizeof dir) n = sizeof dir - 1;
    memcpy(dir, runtime_dir, n);
    while (n > 1 && dir[n - 1] == '/') --n;
    dir[n] = 0;
    snprintf(out, FOVEA_SHM_NAME_MAX, "/fovea.%016llx", (unsigned long long)fovea_fnv1a64(dir));
}

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_NAMES_H */
