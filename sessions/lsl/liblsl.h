// liblsl, loaded at run time. Debian ships no liblsl headers or package; the
// build of liblsl available here is the one in the pylsl wheel. So the few C
// functions the outlets need are declared here with liblsl's own C
// prototypes (lsl_c.h, liblsl 1.14+: stable ABI) and resolved with dlopen.
#pragma once

#include <cstdint>
#include <string>

namespace fovea::lsl {

using lsl_streaminfo = void *;
using lsl_outlet = void *;
using lsl_xml_ptr = void *;

// lsl_channel_format_t
enum ChannelFormat : int32_t { cf_float32 = 1, cf_double64 = 2, cf_string = 3, cf_int32 = 4, cf_int16 = 5,
                               cf_int8 = 6, cf_int64 = 7 };

struct LibLsl {
    lsl_streaminfo (*create_streaminfo)(const char *name, const char *type, int32_t channel_count,
                                        double nominal_srate, int32_t channel_format, const char *source_id);
    void (*destroy_streaminfo)(lsl_streaminfo info);
    lsl_xml_ptr (*get_desc)(lsl_streaminfo info);
    lsl_xml_ptr (*append_child)(lsl_xml_ptr e, const char *name);
    lsl_xml_ptr (*append_child_value)(lsl_xml_ptr e, const char *name, const char *value);
    lsl_outlet (*create_outlet)(lsl_streaminfo info, int32_t chunk_size, int32_t max_buffered);
    void (*destroy_outlet)(lsl_outlet out);
    int32_t (*push_sample_dtp)(lsl_outlet out, const double *data, double timestamp, int32_t pushthrough);
    int32_t (*push_chunk_dtnp)(lsl_outlet out, const double *data, unsigned long data_elements,
                               const double *timestamps, int32_t pushthrough);
    int32_t (*push_sample_strtp)(lsl_outlet out, const char **data, double timestamp, int32_t pushthrough);
    int32_t (*have_consumers)(lsl_outlet out);
    double (*local_clock)();
    int32_t (*library_version)();
    std::string path; // where it was found
};

// Finds liblsl: $FOVEA_LIBLSL, then the loader's search path (liblsl.so.2,
// liblsl.so), then a pylsl wheel in the build's venv next to this program.
// Throws std::runtime_error saying where it looked and how to point at one.
const LibLsl &load_liblsl(const std::string &self_dir);

} // namespace fovea::lsl
