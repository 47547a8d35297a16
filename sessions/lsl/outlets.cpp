#include "sessions/lsl/outlets.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace fovea::lsl {

namespace {
constexpr size_t kBatch = 256;
}

struct Outlets::Outlet {
    sessions::StreamSource stream;
    const sessions::RecordLayout *layout = nullptr;
    std::string source_id;
    fovea_reader *reader = nullptr;
    lsl_outlet outlet = nullptr;
    std::vector<uint8_t> batch;
    std::vector<double> values;       // a batch of samples, row-major
    std::vector<double> stamps;       // their time stamps
    std::vector<std::string> strings; // one sample of a text stream
    std::vector<const char *> cstrs;
    uint64_t pushed = 0, lost = 0;
};

Outlets::Outlets(Client &client, const LibLsl &lib, OutletOptions opt) : client_(client), lib_(lib)
{
    const auto all = client_.streams();
    const nlohmann::json session = nlohmann::json::parse(client_.control(R"({"cmd":"session"})"));
    const nlohmann::json status = nlohmann::json::parse(client_.control(R"({"cmd":"status"})"));
    for (const std::string &name : opt.streams) {
        const fovea_stream_info *found = nullptr;
        std::string known;
        for (const auto &s : all) {
            if (name == s.name) found = &s;
            known += (known.empty() ? "" : ", ") + std::string(s.name);
        }
        if (!found) throw std::runtime_error("unknown stream \"" + name + "\" (this daemon has: " + known + ")");
        auto o = std::make_unique<Outlet>();
        o->stream = {found->id, found->name, found->record_type, found->record_size};
        o->layout = sessions::layout_for(found->record_type);
        if (!o->layout)
            throw std::runtime_error("stream \"" + name + "\" cannot be sent: this version has no channel layout for its "
                                     "record type " + std::to_string(found->record_type));
        const xdf::StreamInfo meta = sessions::stream_info(o->stream, session, status, lib_.local_clock());
        o->source_id = meta.source_id;
        lsl_streaminfo info =
            lib_.create_streaminfo((opt.name_prefix + name).c_str(), meta.type.c_str(), int32_t(meta.channel_count),
                                   meta.nominal_srate, o->layout->text ? cf_string : cf_double64, meta.source_id.c_str());
        if (!info) throw std::runtime_error("liblsl refused the stream info of \"" + name + "\"");
        lsl_xml_ptr desc = lib_.get_desc(info);
        lsl_xml_ptr chans = lib_.append_child(desc, "channels");
        for (const xdf::Channel &c : meta.channels) {
            lsl_xml_ptr ch = lib_.append_child(chans, "channel");
            lib_.append_child_value(ch, "label", c.label.c_str());
            lib_.append_child_value(ch, "unit", c.unit.c_str());
            lib_.append_child_value(ch, "type", c.type.c_str());
        }
        lsl_xml_ptr acq = lib_.append_child(desc, "acquisition");
        lib_.append_child_value(acq, "manufacturer", "Fovea");
        lsl_xml_ptr fv = lib_.append_child(desc, "fovea");
        for (const auto &[tag, text] : sessions::fovea_fields(o->stream, session, status))
            lib_.append_child_value(fv, tag.c_str(), text.c_str());
        // max_buffered is in seconds for a regular stream, in hundreds of samples for an irregular one
        o->outlet = lib_.create_outlet(info, 0, meta.nominal_srate > 0 ? opt.max_buffered_s : opt.max_buffered_s * 10);
        lib_.destroy_streaminfo(info);
        if (!o->outlet) throw std::runtime_error("liblsl could not create the outlet of \"" + name + "\"");
        client_.subscribe(found->id);
        detail::check(fovea_reader_open(client_.get(), found->id, &o->reader));
        o->batch.resize(kBatch * found->record_size);
        o->values.resize(kBatch * o->layout->channels.size());
        o->stamps.resize(kBatch);
        o->strings.resize(o->layout->channels.size());
        o->cstrs.resize(o->layout->channels.size());
        outlets_.push_back(std::move(o));
    }
    if (outlets_.empty()) throw std::runtime_error("no stream to publish");
}

Outlets::~Outlets()
{
    for (auto &o : outlets_) {
        if (o->reader) fovea_reader_close(o->reader);
        if (o->outlet) lib_.destroy_outlet(o->outlet);
    }
}

void Outlets::push(Outlet &o)
{
    const size_t rs = o.stream.record_size;
    for (;;) {
        size_t n = 0;
        uint64_t lost = 0;
        const int r = fovea_read_new(o.reader, o.batch.data(), o.batch.size(), &n, &lost);
        if (r == FOVEA_ERR_RESTARTED) continue; // reattached to a restarted daemon
        detail::check(r);
        o.lost += lost;
        const size_t nch = o.layout->channels.size();
        for (size_t i = 0; i < n; ++i) {
            const uint8_t *rec = o.batch.data() + i * rs;
            fovea_record_header h;
            std::memcpy(&h, rec, sizeof h);
            o.stamps[i] = double(h.t_host_ns) * 1e-9;
            if (o.layout->text) { // rare (state changes): one sample at a time
                sessions::to_strings(*o.layout, rec, o.strings.data());
                for (size_t c = 0; c < o.strings.size(); ++c) o.cstrs[c] = o.strings[c].c_str();
                lib_.push_sample_strtp(o.outlet, o.cstrs.data(), o.stamps[i], 1);
            } else {
                sessions::to_values(*o.layout, rec, o.values.data() + i * nch);
            }
        }
        // The batch as one chunk with a time stamp per sample, sent at once.
        if (n && !o.layout->text) lib_.push_chunk_dtnp(o.outlet, o.values.data(), n * nch, o.stamps.data(), 1);
        o.pushed += n;
        if (n < kBatch) return;
    }
}

bool Outlets::step(int wait_ms)
{
    const int r = fovea_wait(outlets_.front()->reader, wait_ms);
    try {
        for (auto &o : outlets_) push(*o);
    } catch (const Error &) {
        return false;
    }
    return r == FOVEA_OK || r == FOVEA_ERR_TIMEOUT;
}

std::vector<OutletStats> Outlets::stats() const
{
    std::vector<OutletStats> out;
    for (const auto &o : outlets_) out.push_back({o->stream.name, o->source_id, o->pushed, o->lost});
    return out;
}

} // namespace fovea::lsl
