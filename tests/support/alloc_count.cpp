// See alloc_count.h. The counter is a thread_local of the executable
// (initial-exec TLS: reading it never allocates), so a thread's count is not
// disturbed by what other threads do.
#include "alloc_count.h"

#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FOVEA_ALLOC_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define FOVEA_ALLOC_HOOK 1
#endif
#endif

namespace {
__attribute__((tls_model("initial-exec"))) thread_local uint64_t t_allocs = 0;
}

#ifdef FOVEA_ALLOC_HOOK
// The sanitizer runtimes' hook (sanitizer/allocator_interface.h, which GCC
// does not install): called on the allocating thread.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*, size_t),
                                                         void (*)(const volatile void*));

namespace {
void on_malloc(const volatile void*, size_t) { ++t_allocs; }
void on_free(const volatile void*) {}
const int installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
} // namespace

#else
// glibc's own entry points: the interposed functions count and forward, so
// every block still comes from (and goes back to) glibc's allocator, and
// free() needs no wrapper.
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);

void* malloc(size_t n) {
    ++t_allocs;
    return __libc_malloc(n);
}
void* calloc(size_t n, size_t m) {
    ++t_allocs;
    return __libc_calloc(n, m);
}
void* realloc(void* p, size_t n) {
    ++t_allocs;
    return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
    ++t_allocs;
    return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
    ++t_allocs;
    return __libc_memalign(a, n);
}
int posix_memalign(void** out, size_t a, size_t n) {
    if (a < sizeof(void*) || (a & (a - 1))) return 22; // EINVAL, as glibc
    ++t_allocs;
    void* p = __libc_memalign(a, n);
    if (!p && n) return 12; // ENOMEM
    *out = p;
    return 0;
}
}
#endif

namespace fovea::test {

uint64_t thread_allocations() { return t_allocs; }

void allocate_once() {
    // Through a volatile pointer: the compiler may not elide the pair.
    void* (*volatile alloc)(size_t) = std::malloc;
    void* p = alloc(64);
    std::free(p);
}

} // namespace fovea::test
