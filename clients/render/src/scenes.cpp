#include "scenes.h"

#include "dem.h"
#include "scene_room.h"
#include "scene_terrain.h"

namespace fovea::render {

std::unique_ptr<Scene> make_scene(const Options& o) {
    if (o.scene == "terrain") {
        auto t = std::make_unique<TerrainScene>(o.dem.empty() ? synthetic_mars_tile() : load_dem(o.dem), o.lod);
        t->set_wireframe(o.wireframe);
        return t;
    }
    RoomOptions ro;
    ro.radiosity = o.radiosity;
    ro.glints = o.glints;
    ro.cache_dir = o.cache_dir;
    return std::make_unique<RoomScene>(ro);
}

Lens scene_lens(const Options& o) {
    Lens l = o.lens;
    if (l.aperture_m < 0) l.aperture_m = o.scene == "terrain" ? 0.6 : 0.036;
    return l;
}

} // namespace fovea::render
