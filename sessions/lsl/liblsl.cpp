#include "sessions/lsl/liblsl.h"

#include <dlfcn.h>
#include <glob.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <vector>

namespace fovea::lsl {

namespace {

std::vector<std::string> candidates(const std::string &self_dir)
{
    std::vector<std::string> out;
    if (const char *env = std::getenv("FOVEA_LIBLSL")) out.push_back(env);
    out.push_back("liblsl.so.2");
    out.push_back("liblsl.so");
    glob_t g{};
    const std::string pattern = self_dir + "/../venv/lib/python3*/site-packages/pylsl/lib/liblsl.so";
    if (glob(pattern.c_str(), 0, nullptr, &g) == 0)
        for (size_t i = 0; i < g.gl_pathc; ++i) out.push_back(g.gl_pathv[i]);
    globfree(&g);
    return out;
}

template <class F> void bind(void *h, const char *name, F &f, const std::string &path)
{
    f = reinterpret_cast<F>(dlsym(h, name));
    if (!f) throw std::runtime_error(path + " has no " + name + " (liblsl 1.14 or later is needed)");
}

} // namespace

const LibLsl &load_liblsl(const std::string &self_dir)
{
    // Loaded once per process and never unloaded (liblsl keeps threads).
    static std::unique_ptr<LibLsl> lib;
    if (lib) return *lib;
    std::string tried;
    for (const std::string &p : candidates(self_dir)) {
        void *h = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!h) {
            tried += "\n  " + p + ": " + dlerror();
            continue;
        }
        auto l = std::make_unique<LibLsl>();
        l->path = p;
        bind(h, "lsl_create_streaminfo", l->create_streaminfo, p);
        bind(h, "lsl_destroy_streaminfo", l->destroy_streaminfo, p);
        bind(h, "lsl_get_desc", l->get_desc, p);
        bind(h, "lsl_append_child", l->append_child, p);
        bind(h, "lsl_append_child_value", l->append_child_value, p);
        bind(h, "lsl_create_outlet", l->create_outlet, p);
        bind(h, "lsl_destroy_outlet", l->destroy_outlet, p);
        bind(h, "lsl_push_sample_dtp", l->push_sample_dtp, p);
        bind(h, "lsl_push_chunk_dtnp", l->push_chunk_dtnp, p);
        bind(h, "lsl_push_sample_strtp", l->push_sample_strtp, p);
        bind(h, "lsl_have_consumers", l->have_consumers, p);
        bind(h, "lsl_local_clock", l->local_clock, p);
        bind(h, "lsl_library_version", l->library_version, p);
        lib = std::move(l);
        return *lib;
    }
    throw std::runtime_error("liblsl not found; set FOVEA_LIBLSL=/path/to/liblsl.so (the pylsl wheel ships one: "
                             "pip install pylsl). Tried:" + tried);
}

} // namespace fovea::lsl
