// The stage graph on a real segment: nodes are run in the order their
// declared inputs and side inputs imply whatever order they were added in,
// and a graph with a cycle, two writers of a stream or an input nothing
// writes is refused at seal(); a node runs only while some subscriber needs
// one of its outputs, directly or downstream; nodes reactivated after a pause
// are reset first; the segment stamps type, size and seq; the 1€ node
// publishes filtered gaze and never publishes a non-finite coordinate.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "config.h"
#include "fovea_ring.h"
#include "graph/filter_node.h"
#include "graph/stage_graph.h"
#include "segment.h"

using namespace fovea;

namespace {

struct TempRuntime {
    std::string path = (std::filesystem::temp_directory_path() / ("fovea-graph-" + std::to_string(getpid()))).string();
    TempRuntime() { std::filesystem::create_directories(path); }
    ~TempRuntime() { std::filesystem::remove_all(path); }
};

// Copies its input record to its output stream and counts resets.
// The header it emits is wrong on purpose: the segment stamps type and size.
class Relay final : public Node {
public:
    Relay(std::string name, StreamId in, StreamId out, fovea_record_type = FOVEA_REC_GAZE, StreamId side = kNoStream)
        : name_(std::move(name)), in_{in}, out_{out}, side_{side} {}
    std::string_view name() const override { return name_; }
    std::span<const StreamId> inputs() const override { return in_; }
    std::span<const StreamId> side_inputs() const override {
        return side_[0] == kNoStream ? std::span<const StreamId>() : std::span<const StreamId>(side_);
    }
    std::span<const StreamId> outputs() const override { return out_; }
    void process(StreamId, const void*, Emitter& e) override {
        alignas(8) uint8_t rec[256] = {};
        auto* h = reinterpret_cast<fovea_record_header*>(rec);
        h->type = 999;
        h->size = 3;
        h->device_id = 42;
        e.emit(out_[0], rec);
        ++processed;
    }
    void reset() override { ++resets; }
    int processed = 0, resets = 0;

private:
    std::string name_;
    StreamId in_[1], out_[1], side_[1];
};

fovea_gaze_sample gaze_at(double t_s, float x, float y, uint32_t valid = FOVEA_EYE_GAZE) {
    fovea_gaze_sample g{};
    g.h.type = FOVEA_REC_GAZE;
    g.h.size = sizeof g;
    g.h.t_host_ns = int64_t(t_s * 1e9);
    g.h.t_device_ns = FOVEA_TIME_NONE;
    for (auto& e : g.eye) {
        e.x_px = x;
        e.y_px = y;
        e.valid = valid;
    }
    return g;
}

} // namespace

TEST(StageGraph, DemandPropagatesUpstreamAndOnlyNeededStagesRun) {
    TempRuntime rt;
    Segment seg(rt.path, classic_streams());
    StageGraph g(seg);
    auto a = std::make_unique<Relay>("a", FOVEA_STREAM_GAZE, FOVEA_STREAM_GAZE_FILTERED, FOVEA_REC_GAZE_FILTERED);
    auto b = std::make_unique<Relay>("b", FOVEA_STREAM_GAZE_FILTERED, FOVEA_STREAM_GAZE_3D, FOVEA_REC_GAZE_3D);
    auto c = std::make_unique<Relay>("c", FOVEA_STREAM_GAZE_3D, FOVEA_STREAM_EVENTS, FOVEA_REC_EVENT);
    Relay *pa = a.get(), *pb = b.get(), *pc = c.get();
    g.add_source(FOVEA_STREAM_GAZE);
    g.add(std::move(c)); // backwards: seal() sorts them
    g.add(std::move(b));
    g.add(std::move(a));
    g.seal();
    EXPECT_EQ(g.order(), (std::vector<std::string>{"a", "b", "c"}));
    fovea_gaze_sample s = gaze_at(0, 1, 1);

    g.feed(FOVEA_STREAM_GAZE, &s); // nobody needs anything
    EXPECT_EQ(pa->processed + pb->processed + pc->processed, 0);

    g.set_demand(FOVEA_STREAM_EVENTS, +1); // the end of the chain pulls all of it
    EXPECT_TRUE(g.active(0) && g.active(1) && g.active(2));
    g.feed(FOVEA_STREAM_GAZE, &s);
    EXPECT_EQ(pa->processed, 1);
    EXPECT_EQ(pb->processed, 1);
    EXPECT_EQ(pc->processed, 1);
    EXPECT_EQ(seg.stream(FOVEA_STREAM_EVENTS).write_seq, 1u);
    EXPECT_EQ(seg.stream(FOVEA_STREAM_EVENTS).demand, 1u);
    fovea_event ev;
    ASSERT_EQ(fovea_ring_read(seg.base(), &seg.stream(FOVEA_STREAM_EVENTS), 0, &ev, sizeof ev), FOVEA_RING_OK);
    EXPECT_EQ(ev.h.type, FOVEA_REC_EVENT) << "the segment stamps the type of its stream";
    EXPECT_EQ(ev.h.size, sizeof(fovea_event));
    EXPECT_EQ(ev.h.seq, 0u);
    EXPECT_EQ(ev.h.device_id, 42) << "the producer's fields stay";

    g.set_demand(FOVEA_STREAM_EVENTS, -1);
    g.set_demand(FOVEA_STREAM_GAZE_FILTERED, +1); // only the first stage
    EXPECT_TRUE(g.active(0));
    EXPECT_FALSE(g.active(1));
    EXPECT_FALSE(g.active(2));
    g.feed(FOVEA_STREAM_GAZE, &s);
    EXPECT_EQ(pa->processed, 2);
    EXPECT_EQ(pb->processed, 1);
    EXPECT_EQ(pc->processed, 1);
    EXPECT_EQ(seg.stream(FOVEA_STREAM_GAZE_3D).flags & FOVEA_STREAM_ACTIVE, 0u);

    // Reactivated stages are reset before their first record; the running one is not.
    int resets_a = pa->resets, resets_b = pb->resets;
    g.set_demand(FOVEA_STREAM_GAZE_3D, +1);
    g.feed(FOVEA_STREAM_GAZE, &s);
    EXPECT_EQ(pa->resets, resets_a);
    EXPECT_EQ(pb->resets, resets_b + 1);

    auto d = g.describe();
    ASSERT_EQ(d.size(), 3u);
    EXPECT_EQ(d[1]["processed"], 2);
    EXPECT_EQ(d[2]["active"], false);
}

TEST(FilterNode, PublishesFilteredGazeAndSurvivesBadSamples) {
    TempRuntime rt;
    Segment seg(rt.path, classic_streams());
    StageGraph g(seg);
    DaemonConfig cfg;
    g.add_source(FOVEA_STREAM_GAZE);
    g.add(std::make_unique<FilterNode>(cfg));
    g.seal();
    g.set_demand(FOVEA_STREAM_GAZE_FILTERED, +1);
    auto& fd = seg.stream(FOVEA_STREAM_GAZE_FILTERED);
    fovea_gaze_sample out;
    double t = 0;
    auto push = [&](float x, float y, uint32_t valid = FOVEA_EYE_GAZE) {
        fovea_gaze_sample s = gaze_at(t += 0.004, x, y, valid);
        s.h.seq = seg.stream(FOVEA_STREAM_GAZE).write_seq;
        g.feed(FOVEA_STREAM_GAZE, &s);
        EXPECT_EQ(fovea_ring_read(seg.base(), &fd, fd.write_seq - 1, &out, sizeof out), FOVEA_RING_OK);
        return out;
    };
    for (int i = 0; i < 50; ++i) push(500, 300);
    EXPECT_NEAR(out.eye[0].x_px, 500, 1e-3);
    EXPECT_EQ(out.h.type, FOVEA_REC_GAZE_FILTERED);
    EXPECT_NEAR(out.eye[0].x_norm, 500 / cfg.screen.width_px, 1e-6);
    // A NaN marked valid, an Inf, and a blink: flagged invalid, never published as a value...
    for (float bad : {NAN, INFINITY, -INFINITY}) {
        fovea_gaze_sample o = push(bad, 300);
        EXPECT_FALSE(o.eye[0].valid & FOVEA_EYE_GAZE);
    }
    push(0, 0, FOVEA_EYE_BLINK);
    // ...and the state is not poisoned: the next good sample comes out finite at once.
    fovea_gaze_sample o = push(700, 400);
    EXPECT_TRUE(std::isfinite(o.eye[0].x_px));
    EXPECT_NEAR(o.eye[0].x_px, 700, 1e-3) << "restart passes the first sample through";
    EXPECT_TRUE(o.eye[0].valid & FOVEA_EYE_GAZE);
}

TEST(StageGraph, SideInputsOrderNodesToo) {
    TempRuntime rt;
    Segment seg(rt.path, classic_streams());
    StageGraph g(seg);
    g.add_source(FOVEA_STREAM_GAZE);
    g.add_source(FOVEA_STREAM_HEAD_POSE);
    // "uses" peeks at what "makes" writes: it must run after it.
    g.add(std::make_unique<Relay>("uses", FOVEA_STREAM_GAZE, FOVEA_STREAM_GAZE_3D, FOVEA_REC_GAZE_3D,
                                  FOVEA_STREAM_GAZE_FILTERED));
    g.add(std::make_unique<Relay>("makes", FOVEA_STREAM_GAZE, FOVEA_STREAM_GAZE_FILTERED));
    g.add(std::make_unique<Relay>("head", FOVEA_STREAM_HEAD_POSE, FOVEA_STREAM_EVENTS));
    g.seal();
    EXPECT_EQ(g.order(), (std::vector<std::string>{"makes", "uses", "head"}));
    // Demand on the side reader keeps the side input's writer running.
    g.set_demand(FOVEA_STREAM_GAZE_3D, +1);
    EXPECT_TRUE(g.active(0) && g.active(1));
    EXPECT_FALSE(g.active(2));
    // Head records enter the graph like gaze does.
    g.set_demand(FOVEA_STREAM_EVENTS, +1);
    fovea_head_pose p{};
    g.feed(FOVEA_STREAM_HEAD_POSE, &p);
    EXPECT_EQ(seg.stream(FOVEA_STREAM_EVENTS).write_seq, 1u);
    EXPECT_EQ(seg.stream(FOVEA_STREAM_GAZE_3D).write_seq, 0u) << "a head record runs only head readers";
    auto d = g.describe();
    EXPECT_EQ(d[1]["side_inputs"], nlohmann::json({"gaze.filtered"}));
}

TEST(StageGraph, AWrongGraphIsRefusedAtSeal) {
    TempRuntime rt;
    Segment seg(rt.path, classic_streams());
    auto refused = [&](std::vector<std::unique_ptr<Relay>> nodes) -> std::string {
        StageGraph g(seg);
        g.add_source(FOVEA_STREAM_GAZE);
        for (auto& n : nodes) g.add(std::move(n));
        try {
            g.seal();
        } catch (const std::runtime_error& e) {
            return e.what();
        }
        return "";
    };
    std::vector<std::unique_ptr<Relay>> cyc;
    cyc.push_back(std::make_unique<Relay>("x", FOVEA_STREAM_GAZE_3D, FOVEA_STREAM_GAZE_FILTERED));
    cyc.push_back(std::make_unique<Relay>("y", FOVEA_STREAM_GAZE_FILTERED, FOVEA_STREAM_GAZE_3D));
    EXPECT_EQ(refused(std::move(cyc)), "graph: the nodes x, y form a cycle");
    std::vector<std::unique_ptr<Relay>> two;
    two.push_back(std::make_unique<Relay>("x", FOVEA_STREAM_GAZE, FOVEA_STREAM_GAZE_FILTERED));
    two.push_back(std::make_unique<Relay>("y", FOVEA_STREAM_GAZE, FOVEA_STREAM_GAZE_FILTERED));
    EXPECT_EQ(refused(std::move(two)), "graph: nodes \"x\" and \"y\" both write \"gaze.filtered\"");
    std::vector<std::unique_ptr<Relay>> orphan;
    orphan.push_back(std::make_unique<Relay>("x", FOVEA_STREAM_HEAD_POSE, FOVEA_STREAM_EVENTS));
    EXPECT_EQ(refused(std::move(orphan)), "graph: node \"x\" reads \"head\", which nothing writes");
    std::vector<std::unique_ptr<Relay>> over;
    over.push_back(std::make_unique<Relay>("x", FOVEA_STREAM_EVENTS, FOVEA_STREAM_GAZE));
    EXPECT_NE(refused(std::move(over)).find("which a device writes"), std::string::npos);
}
