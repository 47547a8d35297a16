// Samples per second through Segment::publish + the stage graph, in-process:
// what a device thread does per sample once the adaptor has read it.
#include <sched.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "config.h"
#include "foundation/clock.h"
#include "graph/events_node.h"
#include "graph/filter_node.h"
#include "graph/gaze3d_node.h"
#include "graph/stage_graph.h"
#include "observer.h"
#include "segment.h"
#include "stats.h"
#include "subprocess.h"
#include "throughput.h"

namespace fovea::bench {

TempRuntime::TempRuntime() {
    char tmpl[] = "/tmp/fovea-bench-XXXXXX";
    if (!mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
}
TempRuntime::~TempRuntime() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
}

namespace {

constexpr int64_t kPeriodNs = 500'000; // a 2 kHz binocular tracker

// A few seconds of realistic binocular gaze (fixations, saccades, pursuit,
// blinks, vergence) from the observer model, as a device would report it.
std::vector<fovea_gaze_sample> make_samples(const Screen& sc, size_t n) {
    sim::ObserverParams p;
    p.screen = sc;
    p.pursuit_prob = 0.2;
    sim::Observer obs(p);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::vector<fovea_gaze_sample> out(n);
    for (size_t k = 0; k < n; ++k) {
        const sim::Truth& tr = obs.at(int64_t(k) * kPeriodNs);
        fovea_gaze_sample& s = out[k];
        s = fovea_gaze_sample{};
        s.source_seq = k;
        for (int e = 0; e < 2; ++e) {
            fovea_eye& ey = s.eye[e];
            ey = fovea_eye{NAN, NAN, NAN, NAN, NAN, {NAN, NAN, NAN}, NAN, {NAN, NAN}, 0};
            if (!tr.eye[e].open) {
                ey.valid = FOVEA_EYE_BLINK;
                continue;
            }
            const double x = sc.x_px(tr.eye[e].x_deg + noise(rng)), y = sc.y_px(tr.eye[e].y_deg + noise(rng));
            ey.x_px = float(x);
            ey.y_px = float(y);
            ey.x_norm = float(x / sc.width_px);
            ey.y_norm = float(y / sc.height_px);
            ey.pupil_mm = float(tr.eye[e].pupil_mm);
            ey.valid = FOVEA_EYE_GAZE | FOVEA_EYE_PUPIL;
        }
    }
    return out;
}

fovea_head_pose still_head() {
    fovea_head_pose p{};
    p.h.flags = FOVEA_POSE_POSITION | FOVEA_POSE_ORIENTATION;
    p.position_m[1] = 1.2f;
    p.orientation[0] = 1;
    return p;
}

} // namespace

nlohmann::json graph_rate(const GraphRateOptions& o) {
    TempRuntime rt;
    DaemonConfig cfg = parse_config("", "<bench>");
    cfg.eye_rate_hz = 1e9 / double(kPeriodNs);
    Segment seg(rt.path(), classic_streams());
    seg.set_unannounced_wake_ns(o.unannounced_wake_ns);
    StageGraph graph(seg);
    graph.add_source(FOVEA_STREAM_GAZE);
    graph.add_source(FOVEA_STREAM_HEAD_POSE);
    if (o.graph) {
        graph.add(std::make_unique<FilterNode>(cfg));
        graph.add(std::make_unique<Gaze3DNode>(cfg, seg));
        graph.add(std::make_unique<EventsNode>(cfg));
    }
    graph.seal();
    if (o.graph) {
        for (uint32_t i = 0; i < FOVEA_STREAM_COUNT; ++i) graph.set_demand(fovea_stream_id(i), +1);
    }
    if (o.pin) set_thread_affinity({0});

    const std::vector<fovea_gaze_sample> samples = make_samples(cfg.screen, 20'000);
    fovea_head_pose head = still_head();
    std::vector<double> rates, ns_per;
    uint64_t k = 0;
    for (int r = 0; r < o.rounds; ++r) {
        const int64_t t0 = mono_ns();
        for (uint64_t i = 0; i < o.samples; ++i, ++k) {
            fovea_gaze_sample s = samples[k % samples.size()];
            s.h.type = FOVEA_REC_GAZE;
            s.h.size = sizeof s;
            s.h.t_host_ns = s.h.t_device_ns = int64_t(k) * kPeriodNs; // model time: the stages see 2 kHz
            seg.publish(FOVEA_STREAM_GAZE, &s);
            graph.feed(FOVEA_STREAM_GAZE, &s);
            if (k % 8 == 0) { // a 250 Hz head tracker beside it
                head.h.type = FOVEA_REC_HEAD_POSE;
                head.h.size = sizeof head;
                head.h.t_host_ns = s.h.t_host_ns;
                seg.publish(FOVEA_STREAM_HEAD_POSE, &head);
                graph.feed(FOVEA_STREAM_HEAD_POSE, &head); // head records enter the graph, as in fovead
            }
        }
        const double dt = double(mono_ns() - t0);
        rates.push_back(double(o.samples) * 1e9 / dt);
        ns_per.push_back(dt / double(o.samples));
    }
    nlohmann::json published;
    uint64_t wakes = 0;
    for (StreamId i = 0; i < seg.stream_count(); ++i) {
        published[seg.spec(i).name] = __atomic_load_n(&seg.stream(i).write_seq, __ATOMIC_ACQUIRE);
        wakes += seg.wake_calls(i);
    }
    auto r1 = [](double x) { return std::round(x * 10) / 10; };
    std::vector<double> rs = rates, ns = ns_per;
    return {{"samples_per_round", o.samples},
            {"rounds", o.rounds},
            {"graph", o.graph},
            {"pinned", o.pin},
            {"wake_rule", o.unannounced_wake_ns ? "counted (1.1)" : "every publish (1.0)"},
            {"wake_syscalls_per_sample", std::round(double(wakes) / double(k) * 1000) / 1000},
            {"samples_per_s_p50", std::round(percentile(rs, 50))},
            {"ns_per_sample_p50", r1(percentile(ns, 50))},
            {"published", published}};
}

} // namespace fovea::bench
