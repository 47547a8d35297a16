// Test support: a read-only view of a daemon's segment that finds streams by
// name in the whole stream table (protocol 1.1: ids past the inline
// stream_count live at stream_table_offset) and reads their records with the
// protocol's reference ring reader. Independent of the
// client libraries, so the daemon side is tested on its own.
#pragma once

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fovea_names.h"
#include "fovea_protocol.h"
#include "fovea_ring.h"

namespace fovea::test {

class SegmentView {
public:
    explicit SegmentView(const std::string& runtime_dir) {
        char name[FOVEA_SHM_NAME_MAX];
        fovea_shm_name(runtime_dir.c_str(), name);
        int fd = shm_open(name, O_RDONLY, 0);
        if (fd < 0) throw std::runtime_error(std::string("shm_open ") + name);
        struct stat st;
        fstat(fd, &st);
        size_ = size_t(st.st_size);
        void* p = mmap(nullptr, size_, PROT_READ, MAP_SHARED, fd, 0);
        close(fd);
        if (p == MAP_FAILED) throw std::runtime_error("mmap");
        base_ = static_cast<const uint8_t*>(p);
    }
    ~SegmentView() { munmap(const_cast<uint8_t*>(base_), size_); }
    SegmentView(const SegmentView&) = delete;
    SegmentView& operator=(const SegmentView&) = delete;

    const fovea_shm_header& header() const { return *reinterpret_cast<const fovea_shm_header*>(base_); }
    uint32_t count() const {
        uint32_t n = header().stream_total;
        return n ? n : header().stream_count;
    }
    std::optional<uint32_t> find(const std::string& name) const {
        for (uint32_t i = 0; i < count(); ++i)
            if (name == desc(i).name) return i;
        return std::nullopt;
    }
    const fovea_stream_desc& desc(uint32_t id) const {
        const fovea_shm_header& h = header();
        if (id < h.stream_count) return h.streams[id];
        return *reinterpret_cast<const fovea_stream_desc*>(base_ + h.stream_table_offset +
                                                           size_t(id - h.stream_count) * h.stream_desc_size);
    }
    uint64_t write_seq(uint32_t id) const { return fovea_ring_write_seq(&desc(id)); }
    // Records [from, write_seq) still in the ring.
    template <typename Rec>
    std::vector<Rec> read_from(uint32_t id, uint64_t from) const {
        std::vector<Rec> out;
        const fovea_stream_desc& d = desc(id);
        uint64_t end = fovea_ring_write_seq(&d);
        if (end > d.slot_count && from < end - d.slot_count) from = end - d.slot_count;
        for (uint64_t q = from; q < end; ++q) {
            Rec r;
            if (fovea_ring_read(base_, &d, q, &r, sizeof r) == FOVEA_RING_OK) out.push_back(r);
        }
        return out;
    }
    template <typename Rec>
    std::optional<Rec> latest(uint32_t id) const {
        uint64_t end = write_seq(id);
        if (!end) return std::nullopt;
        auto v = read_from<Rec>(id, end - 1);
        if (v.empty()) return std::nullopt;
        return v.back();
    }

private:
    const uint8_t* base_ = nullptr;
    size_t size_ = 0;
};

} // namespace fovea::test
