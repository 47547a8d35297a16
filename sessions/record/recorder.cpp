#include "sessions/record/recorder.h"

#include "fovea_seat.h"

#include <cstring>
#include <stdexcept>
#include <time.h>

namespace fovea::sessions {

namespace {

constexpr auto kOffsetInterval = std::chrono::seconds(5);   // LabRecorder's
constexpr auto kBoundaryInterval = std::chrono::seconds(10); // LabRecorder's
constexpr size_t kBatch = 256;                               // records per read

double mono_s()
{
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

std::string known_streams(Client &c)
{
    std::string out;
    for (const auto &s : c.streams()) out += (out.empty() ? "" : ", ") + std::string(s.name);
    return out;
}

} // namespace

struct Recorder::Source {
    StreamSource stream;
    const RecordLayout *layout = nullptr;
    uint32_t xdf_id = 0;
    fovea_reader *reader = nullptr;
    std::vector<uint8_t> batch;       // kBatch records as read
    std::vector<double> timestamps;   // pending since the last flush
    std::vector<double> values;
    std::vector<std::string> strings;
    uint64_t samples = 0, lost = 0, restarts = 0;
    uint64_t taken_through = 0; // seq of the record take_latest() took
    bool has_taken = false;
    ~Source()
    {
        if (reader) fovea_reader_close(reader);
    }
};

Recorder::Recorder(Client &client, RecordOptions opt) : client_(client), opt_(std::move(opt))
{
    const auto all = client_.streams();
    std::vector<StreamSource> wanted;
    if (opt_.streams.empty()) {
        for (const auto &s : all) {
            if (layout_for(s.record_type))
                wanted.push_back({s.id, s.name, s.record_type, s.record_size});
            else
                not_recorded_.push_back(std::string(s.name) + " (record type " + std::to_string(s.record_type) + ")");
        }
    } else {
        for (const std::string &name : opt_.streams) {
            const fovea_stream_info *found = nullptr;
            for (const auto &s : all)
                if (name == s.name) found = &s;
            if (!found)
                throw std::runtime_error("unknown stream \"" + name + "\" (this daemon has: " + known_streams(client_) +
                                         ")");
            if (!layout_for(found->record_type))
                throw std::runtime_error("stream \"" + name + "\" cannot be recorded: this version has no XDF channel "
                                         "layout for its record type " + std::to_string(found->record_type) +
                                         "; leave it out");
            wanted.push_back({found->id, found->name, found->record_type, found->record_size});
        }
    }
    if (wanted.empty()) throw std::runtime_error("no stream to record");

    const nlohmann::json session = nlohmann::json::parse(client_.control(R"({"cmd":"session"})"));
    const nlohmann::json status = nlohmann::json::parse(client_.control(R"({"cmd":"status"})"));
    writer_ = std::make_unique<xdf::Writer>(opt_.path);
    const double now = mono_s();
    for (const StreamSource &w : wanted) {
        auto s = std::make_unique<Source>();
        s->stream = w;
        s->layout = layout_for(w.record_type);
        s->xdf_id = writer_->add_stream(stream_info(w, session, status, now));
        client_.subscribe(w.id); // the daemon computes a derived stream only while someone needs it
        detail::check(fovea_reader_open(client_.get(), w.id, &s->reader));
        s->batch.resize(kBatch * w.record_size);
        // A state stream (device status, seat) publishes on change only: its
        // newest record says the state at the start.
        if (s->layout->record_type == FOVEA_REC_DEVICE_STATUS || s->layout->record_type == FOVEA_REC_SEAT_STATE)
            take_latest(*s);
        s->timestamps.reserve(kBatch * 8);
        writer_->clock_offset(s->xdf_id, now, 0.0);
        sources_.push_back(std::move(s));
    }
    writer_->flush();
    if (opt_.sync) writer_->sync();
    start_ = last_flush_ = last_offset_ = last_boundary_ = std::chrono::steady_clock::now();
}

Recorder::~Recorder() = default;

void Recorder::take_latest(Source &s)
{
    if (fovea_latest(s.reader, s.batch.data(), s.stream.record_size) != FOVEA_OK) return;
    fovea_record_header h;
    std::memcpy(&h, s.batch.data(), sizeof h);
    s.taken_through = h.seq; // a record published meanwhile is read again by take(): skip it there
    s.has_taken = true;
    append(s, s.batch.data());
    ++s.samples;
}

void Recorder::append(Source &s, const uint8_t *rec)
{
    const size_t nch = s.layout->channels.size();
    fovea_record_header h;
    std::memcpy(&h, rec, sizeof h);
    s.timestamps.push_back(double(h.t_host_ns) * 1e-9);
    if (s.layout->text) {
        s.strings.resize(s.strings.size() + nch);
        to_strings(*s.layout, rec, s.strings.data() + s.strings.size() - nch);
    } else {
        s.values.resize(s.values.size() + nch);
        to_values(*s.layout, rec, s.values.data() + s.values.size() - nch);
    }
}

void Recorder::take(Source &s)
{
    const size_t rs = s.stream.record_size;
    for (;;) {
        size_t n = 0;
        uint64_t lost = 0;
        const int r = fovea_read_new(s.reader, s.batch.data(), s.batch.size(), &n, &lost);
        if (r == FOVEA_ERR_RESTARTED) {
            ++s.restarts; // the reader reattached to the new daemon; its records follow
            continue;
        }
        detail::check(r);
        s.lost += lost;
        for (size_t i = 0; i < n; ++i) {
            const uint8_t *rec = s.batch.data() + i * rs;
            if (s.has_taken) {
                fovea_record_header h;
                std::memcpy(&h, rec, sizeof h);
                if (h.seq <= s.taken_through) continue;
                s.has_taken = false;
            }
            append(s, rec);
            ++s.samples;
        }
        if (n < kBatch) return;
    }
}

bool Recorder::step(int wait_ms)
{
    if (finished_) return false;
    const int r = fovea_wait(sources_.front()->reader, wait_ms);
    bool alive = r == FOVEA_OK || r == FOVEA_ERR_TIMEOUT;
    try {
        for (auto &s : sources_) take(*s);
    } catch (const Error &) {
        alive = false; // the daemon went away: keep what we have
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_flush_ >= opt_.flush_interval || !alive) flush();
    return alive;
}

void Recorder::flush()
{
    const auto now = std::chrono::steady_clock::now();
    for (auto &s : sources_) {
        if (s->layout->text)
            writer_->string_samples(s->xdf_id, s->timestamps, s->strings);
        else
            writer_->samples(s->xdf_id, s->timestamps, s->values);
        s->timestamps.clear();
        s->values.clear();
        s->strings.clear();
    }
    if (now - last_offset_ >= kOffsetInterval) {
        const double t = mono_s();
        for (auto &s : sources_) writer_->clock_offset(s->xdf_id, t, 0.0);
        last_offset_ = now;
    }
    if (now - last_boundary_ >= kBoundaryInterval) {
        writer_->boundary();
        last_boundary_ = now;
    }
    last_flush_ = now;
    try {
        const auto t = std::chrono::steady_clock::now();
        writer_->flush();
        if (opt_.sync) writer_->sync();
        flush_ms_.push_back(std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t).count());
        disk_error_.clear();
    } catch (const xdf::Error &e) {
        disk_error_ = e.what();
        if (writer_->bytes_buffered() > opt_.max_buffer)
            throw std::runtime_error(disk_error_ + "; " + std::to_string(writer_->bytes_buffered() >> 20) +
                                     " MiB could not be written, recording stopped (the file holds everything "
                                     "up to its last complete chunk)");
    }
}

void Recorder::finish()
{
    if (finished_) return;
    finished_ = true;
    for (auto &s : sources_) {
        try {
            take(*s);
        } catch (const Error &) {
        }
    }
    flush();
    if (!disk_error_.empty()) throw std::runtime_error(disk_error_);
    writer_->close();
}

RecordProgress Recorder::progress() const
{
    RecordProgress p;
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    p.bytes_on_file = writer_->bytes_on_file();
    p.bytes_buffered = writer_->bytes_buffered();
    p.disk_error = disk_error_;
    for (const auto &s : sources_) p.streams.push_back({s->stream.name, s->samples, s->lost, s->restarts});
    return p;
}

} // namespace fovea::sessions
