/*
 * Names of the daemon's rendezvous points, derived from its runtime folder
 * (part of the protocol: every client language computes the same names).
 *   shared memory: "/fovea." + 16 lowercase hex digits of FNV-1a-64 over the
 *                  runtime folder's absolute path (no trailing slash)
 *   control socket: RUNTIME/control        lock file: RUNTIME/fovead.lock
 * When another user holds the canonical shared-memory name (anyone may create
 * names in /dev/shm), the daemon uses the canonical name + "." + 16 hex
 * digits instead and writes it to RUNTIME/segment; clients read that file
 * first (only if the runtime folder's owner wrote it).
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
#define FOVEA_SEGMENT_FILE "segment"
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

/* 1 if name is one RUNTIME/segment may give: canonical, or canonical "."
 * followed by 16 lowercase hex digits. */
static inline int fovea_shm_name_valid(const char *name, const char *canonical)
{
    size_t n = strlen(canonical);
    if (strncmp(name, canonical, n) != 0) return 0;
    if (name[n] == 0) return 1;
    if (name[n] != '.' || strlen(name + n + 1) != 16) return 0;
    for (const char *p = name + n + 1; *p; ++p)
        if (!((*p >= '0' && *p <= '9') || (*p >= 'a' && *p <= 'f'))) return 0;
    return 1;
}

#ifdef __cplusplus
}
#endif

#endif /* FOVEA_NAMES_H */
