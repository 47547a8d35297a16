#include "options.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>

namespace fovea::render {

bool parse_options(int argc, char** argv, Options& o, int& exit_code) {
    CLI::App app{"fovea-view: gaze-contingent depth of field and terrain LOD (Fovea reference renderer)"};
    std::string size, dof_method = "seed", lod_mode = "gaze";
    app.add_option("--scene", o.scene, "room | terrain")->check(CLI::IsMember({"room", "terrain"}));
    app.add_flag("--headless", o.headless, "EGL surfaceless, no window or display");
    app.add_option("--size", size, "WxH in pixels");
    app.add_option("--frames", o.frames, "frames to render (0: until closed; headless default 1)")->check(CLI::Range(0, 1000000));
    app.add_option("--fps", o.fps, "virtual frame rate of headless and scripted runs")->check(CLI::Range(1.0, 1000.0));
    app.add_option("--out", o.out, "write the last frame as PNG");
    app.add_option("--observer-out", o.observer_out, "write the observer view of the last frame as PNG");
    app.add_flag("--observer", o.observer, "open a second window with the observer view");
    app.add_option("--gaze", o.gaze, "daemon | script:FILE | fixed:X,Y (normalized, origin top-left)");
    app.add_option("--record", o.record, "write the gaze used to FILE (script format)");
    app.add_option("--runtime-dir", o.runtime_dir,
                   "daemon gaze/head: fovead's runtime folder (default $FOVEA_RUNTIME_DIR, else "
                   "$XDG_RUNTIME_DIR/fovea, else /run/fovea), as fovead and fovea take it");
    app.add_flag("!--no-markers", o.markers, "hide the gaze markers on the subject view");
    app.add_flag("!--no-dof", o.dof, "pinhole image, no depth of field");
    app.add_option("--dof-method", dof_method, "seed | gather")->check(CLI::IsMember({"seed", "gather"}));
    app.add_option("--downsample", o.dof_settings.downsample, "near CoC downsample per axis")->check(CLI::Range(1, 16));
    app.add_option("--taps", o.dof_settings.taps, "Poisson taps: 8 16 22 32 43 49 71")
        ->check(CLI::IsMember({8, 16, 22, 32, 43, 49, 71}));
    app.add_flag("--adaptive-taps", o.dof_settings.adaptive_taps, "taps grow with the blur radius, up to 71");
    app.add_option("--tap-spacing", o.dof_settings.tap_spacing_px, "adaptive taps: target spacing, px")->check(CLI::Range(0.5, 8.0));
    app.add_flag("--tile-skip", o.dof_settings.tile_skip, "skip blur in tiles under 0.5 px and unneeded near passes");
    app.add_option("--aperture", o.lens.aperture_m, "aperture diameter a, metres")->check(CLI::Range(0.0, 1.0));
    app.add_option("--focal", o.lens.focal_m, "focal length f, metres")->check(CLI::Range(0.001, 1.0));
    app.add_option("--focus-tau", o.focus_tau_s, "focus adaptation time constant, s")->check(CLI::Range(0.0, 10.0));
    app.add_option("--focus-disk", o.focus_disk_deg, "focus estimate disk radius, degrees")->check(CLI::Range(0.05, 10.0));
    app.add_option("--dem", o.dem, "DEM tile (fovea-dem format); default: synthetic Mars");
    app.add_option("--lod", lod_mode, "full | distance | gaze")->check(CLI::IsMember({"full", "distance", "gaze"}));
    app.add_option("--lod-tolerance", o.lod.tolerance_px, "foveal screen-space error, px")->check(CLI::Range(0.05, 100.0));
    app.add_option("--gaze-levels", o.lod.acuity.max_gaze_levels, "max levels the gaze term may remove")->check(CLI::Range(0, 5));
    app.add_option("--fovea-deg", o.lod.acuity.fovea_deg, "LOD acuity model: foveal radius, degrees")->check(CLI::Range(0.0, 30.0));
    app.add_flag("--lod-strict", o.lod.strict, "bound the error next to coarser neighbours too (more triangles)");
    app.add_flag("--wireframe", o.wireframe, "terrain wireframe over the shading");
    app.add_option("--bench", o.bench, "dof | lod | effects")->check(CLI::IsMember({"dof", "lod", "effects"}));
    app.add_flag("--exposure", o.effects.exposure, "exposure adapts to the luminance around the gaze");
    app.add_option("--exposure-tau", o.effects.exposure_tau_s, "exposure adaptation time constant, s")->check(CLI::Range(0.0, 60.0));
    app.add_option("--exposure-disk", o.effects.exposure_disk_deg, "exposure metering disk radius, degrees")->check(CLI::Range(0.1, 30.0));
    app.add_flag("--afterimages", o.effects.afterimages, "negative after-images of the recent scanpath");
    app.add_option("--afterimage-tau", o.effects.afterimage_tau_s, "retinal adaptation time constant, s")->check(CLI::Range(0.0, 60.0));
    app.add_option("--afterimage-strength", o.effects.afterimage_strength, "after-image gain")->check(CLI::Range(0.0, 4.0));
    app.add_option("--head", o.head, "none | daemon | script:FILE | fixed:YAW,PITCH,ROLL (degrees)");
    app.add_option("--record-head", o.record_head, "write the head angles used to FILE (head script format)");
    app.add_option("--stereo", o.stereo, "none | sbs (side by side) | windows (one per eye)")
        ->check(CLI::IsMember({"none", "sbs", "windows"}));
    app.add_option("--out-right", o.out_right, "--stereo windows: write the right eye's last frame as PNG");
    app.add_option("--ipd", o.ipd_m, "interpupillary distance, m")->check(CLI::Range(0.0, 0.2));
    app.add_option("--convergence", o.convergence_m, "stereo zero-parallax distance, m (0: focus)")->check(CLI::Range(0.0, 10000.0));
    app.add_option("--video", o.video, "chroma-key self view: test | y4m:FILE | v4l2:/dev/videoN");
    app.add_option("--key", o.key_colour, "drape colour: blue | green")->check(CLI::IsMember({"blue", "green"}));
    app.add_flag("!--no-radiosity", o.radiosity, "room: direct light only (no radiosity solution)");
    app.add_flag("!--no-glints", o.glints, "room: no environment-mapped highlights");
    app.add_option("--scanpath", o.scanpath, "draw the 3D scanpath of a recording (XDF: events, gaze.3d, head)");
    app.add_option("--cache-dir", o.cache_dir, "radiosity cache folder (default $XDG_CACHE_HOME/fovea-view)");
    app.add_flag("--json", o.json, "bench output as JSON");
    app.add_option("--bench-images", o.bench_images, "folder for the bench's PNG images");
    app.add_option("--repeats", o.bench_repeats, "timed repeats per bench measurement")->check(CLI::Range(1, 100));
    app.add_option("--predict", o.predict_ms, "daemon gaze: focus and LOD follow the gaze predicted MS ahead")->check(CLI::Range(0.0, 100.0));
    app.add_option("--display-error", o.display_error, "daemon gaze: write the display-time foveal error (JSON)");
    app.add_option("--truth-stream", o.truth_stream, "--display-error: the noise-free twin's gaze stream");
    app.add_option("--bench-frames", o.bench_frames, "--bench dof: only these frames (comma-separated names)");
    app.add_option("--reference-samples", o.reference_samples, "--bench dof: most accumulation samples")->check(CLI::Range(16, 4096));
    app.add_flag("--half-res", o.dof_settings.half_res, "gather blurs of --half-from px and more at half resolution");
    app.add_option("--half-from", o.dof_settings.half_from_px, "half-resolution gather from this radius, px")->check(CLI::Range(1.0, 64.0));
    app.add_option("--half-spacing", o.dof_settings.half_spacing_px, "tap spacing of the half-resolution gather, px")->check(CLI::Range(0.5, 8.0));
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        exit_code = app.exit(e);
        return false;
    }
    if (!size.empty()) {
        int w = 0, h = 0;
        char x = 0, extra = 0;
        if (std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 ||
            h < 16 || w > 8192 || h > 8192) {
            std::fprintf(stderr, "--size must be WxH with 16..8192 each (got '%s')\n", size.c_str());
            exit_code = 2;
            return false;
        }
        o.width = w;
        o.height = h;
        o.size_given = true;
    }
    o.dof_settings.seed_pipeline = dof_method == "seed";
    o.lod.mode = lod_mode == "full" ? LodMode::Full : lod_mode == "distance" ? LodMode::Distance : LodMode::Gaze;
    if (o.headless && o.frames == 0) o.frames = 1;
    if (!o.bench.empty()) o.headless = true;
    if (!o.out_right.empty() && o.stereo != "windows") {
        std::fprintf(stderr, "--out-right is the right eye of --stereo windows\n");
        exit_code = 2;
        return false;
    }
    if ((o.predict_ms > 0 || !o.display_error.empty()) && o.gaze != "daemon") {
        std::fprintf(stderr, "--predict and --display-error need --gaze daemon (the gaze.predicted stream)\n");
        exit_code = 2;
        return false;
    }
    if (!o.runtime_dir.empty() && o.gaze != "daemon" && o.head != "daemon") {
        std::fprintf(stderr, "--runtime-dir names the daemon of --gaze daemon or --head daemon (neither is given)\n");
        exit_code = 2;
        return false;
    }
    return true;
}

} // namespace fovea::render
