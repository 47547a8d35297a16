// Chroma-key self view: a video source (V4L2 camera, a Y4M video file, or
// the generated test sequence) keyed against the drape on the GPU and shown
// as a billboard where the user stands in the scene.
//
// --video test         generated sequence (chroma_key.h), 320x400 px
// --video y4m:FILE     YUV4MPEG2 4:2:0 file (e.g. ffmpeg -i in.mp4 -pix_fmt yuv420p out.y4m), looped
// --video v4l2:DEVICE  V4L2 capture, YUYV (untested here: this machine has no camera)
#pragma once

#include "chroma_key.h"
#include "gl_util.h"

#include <memory>
#include <string>

namespace fovea::render {

class VideoSource {
public:
    virtual ~VideoSource() = default;
    // The frame for time t (seconds); false when none is new.
    virtual bool frame(double t_s, Image& out) = 0;
    virtual std::string describe() const = 0;
};

std::unique_ptr<VideoSource> make_video_source(const std::string& spec, KeyColour key);

class SelfView {
public:
    SelfView(const std::string& spec, KeyColour key);
    // For keying a given frame (tests): no source.
    explicit SelfView(const KeyParams& p);
    void update(double t_s);
    // Uploads `frame` and keys it into keyed().
    void key(const Image& frame);
    const Texture2D& keyed() const { return keyed_; }
    float aspect() const { return aspect_; } // width / height of the video
    const Framebuffer& keyed_fb() const { return keyed_fb_; }

private:
    KeyParams p_;
    std::unique_ptr<VideoSource> src_;
    Image frame_;
    Texture2D video_, keyed_;
    Framebuffer keyed_fb_;
    Program prog_;
    FullscreenTriangle tri_;
    float aspect_ = 1;
};

} // namespace fovea::render
