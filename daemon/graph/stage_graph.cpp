#include "stage_graph.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace fovea {

namespace {
// emit() recursion guard, per device thread: several sources run their own
// parts of the graph at once.
thread_local int t_depth = 0;
} // namespace

StageGraph::StageGraph(Segment& seg)
    : seg_(seg), n_streams_(seg.stream_count()), readers_(n_streams_), source_(n_streams_, false),
      demand_(new std::atomic<int>[n_streams_]), needed_(new std::atomic<bool>[n_streams_]) {
    for (uint32_t i = 0; i < n_streams_; ++i) demand_[i] = 0, needed_[i] = false;
}

void StageGraph::add_source(StreamId s) {
    if (s >= n_streams_) throw std::runtime_error(fmt::format("graph: source stream {} is not in the segment", s));
    source_[s] = true;
}

void StageGraph::add(std::unique_ptr<Node> n) {
    std::lock_guard lk(mu_);
    if (sealed_) throw std::runtime_error(fmt::format("graph: node \"{}\" added after seal()", n->name()));
    auto slot = std::make_unique<Slot>();
    slot->node = std::move(n);
    slots_.push_back(std::move(slot));
}

void StageGraph::seal() {
    std::lock_guard lk(mu_);
    auto sname = [&](StreamId s) { return s < n_streams_ ? seg_.spec(s).name : fmt::format("#{}", s); };
    // Who writes each stream: a device (source) or exactly one node.
    std::vector<int> writer(n_streams_, -1);
    for (size_t i = 0; i < slots_.size(); ++i) {
        const Node& n = *slots_[i]->node;
        for (StreamId o : n.outputs()) {
            if (o >= n_streams_) throw std::runtime_error(fmt::format("graph: node \"{}\" writes stream {} which is not in the segment", n.name(), o));
            if (source_[o])
                throw std::runtime_error(fmt::format("graph: node \"{}\" writes \"{}\", which a device writes", n.name(), sname(o)));
            if (writer[o] >= 0)
                throw std::runtime_error(fmt::format("graph: nodes \"{}\" and \"{}\" both write \"{}\"",
                                                     slots_[size_t(writer[o])]->node->name(), n.name(), sname(o)));
            writer[o] = int(i);
        }
    }
    // Kahn's algorithm over "writer of an input (or side input) runs first";
    // ties keep the order of add().
    std::vector<std::vector<size_t>> deps(slots_.size());
    for (size_t i = 0; i < slots_.size(); ++i) {
        const Node& n = *slots_[i]->node;
        for (auto list : {n.inputs(), n.side_inputs()})
            for (StreamId in : list) {
                if (in >= n_streams_ || (!source_[in] && writer[in] < 0))
                    throw std::runtime_error(fmt::format("graph: node \"{}\" reads \"{}\", which nothing writes", n.name(), sname(in)));
                if (writer[in] == int(i))
                    throw std::runtime_error(fmt::format("graph: node \"{}\" reads its own output \"{}\"", n.name(), sname(in)));
                if (writer[in] >= 0) deps[i].push_back(size_t(writer[in]));
            }
    }
    std::vector<bool> placed(slots_.size(), false);
    std::vector<std::unique_ptr<Slot>> sorted;
    while (sorted.size() < slots_.size()) {
        bool progress = false;
        for (size_t i = 0; i < slots_.size(); ++i) {
            if (placed[i]) continue;
            if (std::all_of(deps[i].begin(), deps[i].end(), [&](size_t d) { return placed[d]; })) {
                placed[i] = true;
                sorted.push_back(std::move(slots_[i]));
                progress = true;
                break;
            }
        }
        if (!progress) {
            std::string names;
            for (size_t i = 0; i < slots_.size(); ++i)
                if (!placed[i]) names += (names.empty() ? "" : ", ") + std::string(slots_[i]->node->name());
            throw std::runtime_error(fmt::format("graph: the nodes {} form a cycle", names));
        }
    }
    slots_ = std::move(sorted);
    for (auto& r : readers_) r.clear();
    for (auto& p : slots_)
        for (StreamId in : p->node->inputs()) readers_[in].push_back(p.get());
    sealed_ = true;
    recompute();
}

void StageGraph::feed(StreamId stream, const void* record) {
    for (Slot* sl : readers_[stream]) {
        if (!sl->active.load(std::memory_order_relaxed)) continue;
        if (sl->reset_pending.exchange(false, std::memory_order_acquire)) sl->node->reset();
        sl->processed.fetch_add(1, std::memory_order_relaxed);
        sl->node->process(stream, record, *this);
    }
}

void StageGraph::emit(StreamId stream, void* record) {
    seg_.publish(stream, record);
    if (t_depth > 8) return; // seal() refuses cycles; never recurse without bound anyway
    ++t_depth;
    feed(stream, record);
    --t_depth;
}

void StageGraph::set_demand(StreamId stream, int delta) {
    if (stream >= n_streams_) return;
    std::lock_guard lk(mu_);
    int v = demand_[stream].fetch_add(delta) + delta;
    __atomic_store_n(&seg_.stream(stream).demand, uint32_t(std::max(v, 0)), __ATOMIC_RELEASE);
    if (sealed_) recompute();
}

int StageGraph::demand(StreamId stream) const { return stream < n_streams_ ? demand_[stream].load() : 0; }

void StageGraph::recompute() {
    // Walk backwards in run order: a node is needed if a subscriber wants one
    // of its outputs or a needed downstream node reads one of them.
    std::vector<bool> needed(n_streams_);
    for (uint32_t i = 0; i < n_streams_; ++i) needed[i] = demand_[i].load() > 0;
    std::vector<bool> act(slots_.size(), false);
    for (size_t i = slots_.size(); i-- > 0;) {
        const Node& n = *slots_[i]->node;
        for (auto o : n.outputs()) act[i] = act[i] || needed[o];
        if (act[i])
            for (auto list : {n.inputs(), n.side_inputs()})
                for (auto in : list) needed[in] = true;
    }
    for (uint32_t i = 0; i < n_streams_; ++i) needed_[i].store(needed[i], std::memory_order_relaxed);
    for (size_t i = 0; i < slots_.size(); ++i) {
        bool was = slots_[i]->active.load();
        if (act[i] && !was) slots_[i]->reset_pending.store(true, std::memory_order_release);
        slots_[i]->active.store(act[i], std::memory_order_release);
        for (auto o : slots_[i]->node->outputs())
            __atomic_store_n(&seg_.stream(o).flags, act[i] ? FOVEA_STREAM_ACTIVE : 0u, __ATOMIC_RELEASE);
    }
}

std::vector<std::string> StageGraph::order() const {
    std::lock_guard lk(mu_);
    std::vector<std::string> out;
    for (const auto& p : slots_) out.emplace_back(p->node->name());
    return out;
}

void StageGraph::configure(const DaemonConfig& cfg) {
    for (auto& p : slots_) {
        p->node->configure(cfg);
        p->reset_pending.store(true);
    }
}

nlohmann::json StageGraph::describe() const {
    std::lock_guard lk(mu_);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : slots_) {
        const Slot& sl = *p;
        auto names = [&](std::span<const StreamId> ids) {
            nlohmann::json a = nlohmann::json::array();
            for (auto i : ids) a.push_back(seg_.spec(i).name);
            return a;
        };
        out.push_back({{"name", sl.node->name()},
                       {"inputs", names(sl.node->inputs())},
                       {"side_inputs", names(sl.node->side_inputs())},
                       {"outputs", names(sl.node->outputs())},
                       {"active", sl.active.load()},
                       {"processed", sl.processed.load()}});
    }
    return out;
}

} // namespace fovea
