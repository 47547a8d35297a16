#include "stage_graph.h"

#include <algorithm>

#include "segment.h"

namespace fovea {

namespace {
bool contains(std::span<const fovea_stream_id> s, fovea_stream_id id) {
    return std::find(s.begin(), s.end(), id) != s.end();
}
} // namespace

StageGraph::StageGraph(Segment& seg) : seg_(seg) {}

void StageGraph::add(std::unique_ptr<Stage> s) {
    std::lock_guard lk(mu_);
    auto slot = std::make_unique<Slot>();
    slot->stage = std::move(s);
    slots_.push_back(std::move(slot));
    recompute();
}

void StageGraph::feed(fovea_stream_id stream, const void* record) {
    for (auto& p : slots_) {
        Slot& sl = *p;
        if (!sl.active.load(std::memory_order_relaxed) || !contains(sl.stage->inputs(), stream))
            continue;
        if (sl.reset_pending.exchange(false, std::memory_order_acquire)) sl.stage->reset();
        sl.processed.fetch_add(1, std::memory_order_relaxed);
        sl.stage->process(stream, record, *this);
    }
}

void StageGraph::emit(fovea_stream_id stream, void* record) {
    seg_.publish(stream, record);
    if (depth_ > 8) return; // a cycle would be a wiring bug; never recurse without bound
    ++depth_;
    feed(stream, record);
    --depth_;
}

void StageGraph::set_demand(fovea_stream_id stream, int delta) {
    std::lock_guard lk(mu_);
    int v = demand_[stream].fetch_add(delta) + delta;
    __atomic_store_n(&seg_.stream(stream).demand, uint32_t(std::max(v, 0)), __ATOMIC_RELEASE);
    recompute();
}

int StageGraph::demand(fovea_stream_id stream) const { return demand_[stream].load(); }

void StageGraph::recompute() {
    // Walk backwards: a stage is needed if a subscriber wants one of its
    // outputs or a needed downstream stage reads one of them.
    std::array<bool, FOVEA_STREAM_COUNT> needed{};
    for (size_t i = 0; i < FOVEA_STREAM_COUNT; ++i) needed[i] = demand_[i].load() > 0;
    std::vector<bool> act(slots_.size(), false);
    for (size_t i = slots_.size(); i-- > 0;) {
        for (auto o : slots_[i]->stage->outputs()) act[i] = act[i] || needed[o];
        if (act[i])
            for (auto in : slots_[i]->stage->inputs()) needed[in] = true;
    }
    for (size_t i = 0; i < FOVEA_STREAM_COUNT; ++i) needed_[i].store(needed[i], std::memory_order_relaxed);
    for (size_t i = 0; i < slots_.size(); ++i) {
        bool was = slots_[i]->active.load();
        if (act[i] && !was) slots_[i]->reset_pending.store(true, std::memory_order_release);
        slots_[i]->active.store(act[i], std::memory_order_release);
        for (auto o : slots_[i]->stage->outputs())
            __atomic_store_n(&seg_.stream(o).flags, act[i] ? FOVEA_STREAM_ACTIVE : 0u, __ATOMIC_RELEASE);
    }
}

void StageGraph::configure(const DaemonConfig& cfg) {
    for (auto& p : slots_) {
        Slot& sl = *p;
        sl.stage->configure(cfg);
        sl.reset_pending.store(true);
    }
}

nlohmann::json StageGraph::describe() const {
    std::lock_guard lk(mu_);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : slots_) {
        const Slot& sl = *p;
        nlohmann::json in = nlohmann::json::array(), outs = nlohmann::json::array();
        for (auto i : sl.stage->inputs()) in.push_back(seg_.spec(i).name);
        for (auto o : sl.stage->outputs()) outs.push_back(seg_.spec(o).name);
        out.push_back({{"name", sl.stage->name()},
                       {"inputs", in},
                       {"outputs", outs},
                       {"active", sl.active.load()},
                       {"processed", sl.processed.load()}});
    }
    return out;
}

} // namespace fovea
