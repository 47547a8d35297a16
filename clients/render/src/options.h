// Command-line options of fovea-view (parsed in options.cpp with CLI11).
#pragma once

#include "dof.h"
#include "dof_math.h"
#include "gaze_effects.h"
#include "lod.h"

#include <string>

namespace fovea::render {

struct Options {
    std::string scene = "room";      // room | terrain
    bool headless = false;
    int width = 1280, height = 720;
    bool size_given = false;
    int frames = 0;                  // 0: until the window closes (headless: 1)
    double fps = 60.0;               // virtual clock of headless / scripted runs
    std::string out;                 // PNG of the last frame
    std::string observer_out;        // PNG of the observer view of the last frame
    bool observer = false;           // second window with the observer view
    std::string gaze = "fixed:0.5,0.45";
    std::string runtime_dir;         // --gaze/--head daemon: fovead's runtime folder; empty: libfovea's default
    std::string record;              // write the gaze used, in script format
    bool markers = true;             // green/red gaze markers on the subject view
    bool dof = true;
    DofSettings dof_settings;
    Lens lens{-1.0, 0.05, 1.0 / 40.0}; // aperture < 0: the scene's default (scene_lens)
    double focus_tau_s = 0.2;
    double focus_disk_deg = 1.0;
    std::string dem;                 // DEM file; empty: synthetic Mars tile
    LodParams lod;
    bool wireframe = false;
    std::string bench;               // dof | lod
    bool json = false;
    std::string bench_images;        // folder for the bench's PNGs
    int bench_repeats = 5;
    std::string bench_frames;        // --bench dof: only these frames (comma-separated); empty: all
    int reference_samples = 1024;    // --bench dof: most lens samples of the accumulation reference
    GazeEffectSettings effects;      // --exposure, --afterimages
    std::string head = "none";       // none | fixed:Y,P,R | script:FILE | daemon
    std::string record_head;         // write the head angles used (head script format)
    std::string stereo = "none";     // none | sbs (left | right halves of the frame) | windows (one per eye)
    std::string out_right;           // --stereo windows: PNG of the right eye's last frame
    double ipd_m = 0.064;
    double convergence_m = 0;        // zero-parallax distance; 0: the focus distance
    std::string video;               // chroma-key self view: test | y4m:FILE | v4l2:/dev/videoN
    std::string key_colour = "blue"; // blue | green drape
    bool radiosity = true;           // room lit by the cached radiosity solution
    bool glints = true;              // environment-mapped highlights on glossy surfaces
    std::string cache_dir;           // radiosity cache (default $XDG_CACHE_HOME/fovea-view)
    double predict_ms = 0;           // --gaze daemon: focus/LOD follow gaze.predicted at poll + this
    std::string display_error;       // JSON: foveal error at display time vs the truth twin
    std::string truth_stream = "gaze@truth";
    std::string scanpath;            // recording (XDF) whose 3D scanpath is drawn in the scene
};

// Throws CLI::ParseError subclasses; returns false when --help was printed.
bool parse_options(int argc, char** argv, Options& o, int& exit_code);

} // namespace fovea::render
