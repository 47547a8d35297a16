// A stdio FILE that closes itself: a constructor that throws after fopen()
// never runs its destructor, so a raw FILE* member leaks the FILE and its
// descriptor on every refusal (fuzz/fuzz_device_log.cpp found one).
#pragma once

#include <cstdio>
#include <memory>

namespace fovea {

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using UniqueFile = std::unique_ptr<std::FILE, FileCloser>;

} // namespace fovea
