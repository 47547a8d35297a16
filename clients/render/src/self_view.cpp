#include "self_view.h"

#include "video_frames.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

namespace fovea::render {

namespace {

class TestSequence final : public VideoSource {
public:
    explicit TestSequence(KeyColour k) : key_(k) {}
    bool frame(double t, Image& out) override {
        out = make_key_test_frame(320, 400, t, key_).frame;
        return true;
    }
    std::string describe() const override { return "test"; }

private:
    KeyColour key_;
};

// YUV4MPEG2 with 4:2:0 chroma, read whole frames in order and looped: a new
// frame whenever floor(t * fps) changes, at most one per call (a renderer
// slower than the video plays it slower rather than skipping).
class Y4mFile final : public VideoSource {
public:
    explicit Y4mFile(const std::string& path) : path_(path), in_(path, std::ios::binary) {
        if (!in_) throw std::runtime_error("cannot open video " + path);
        std::string header;
        std::getline(in_, header);
        std::istringstream hs(header);
        std::string magic, tok;
        hs >> magic;
        if (magic != "YUV4MPEG2") throw std::runtime_error(path + ": not a YUV4MPEG2 file");
        while (hs >> tok) {
            if (tok[0] == 'W') w_ = std::atoi(tok.c_str() + 1);
            if (tok[0] == 'H') h_ = std::atoi(tok.c_str() + 1);
            if (tok[0] == 'F') {
                int a = 0, b = 1;
                if (std::sscanf(tok.c_str() + 1, "%d:%d", &a, &b) == 2 && a > 0 && b > 0) fps_ = double(a) / b;
            }
            if (tok[0] == 'C' && tok.rfind("C420", 0) != 0) throw std::runtime_error(path + ": only 4:2:0 chroma is supported (got " + tok + ")");
        }
        if (w_ < 2 || h_ < 2 || w_ > 8192 || h_ > 8192) throw std::runtime_error(path + ": bad frame size in the header");
        data_start_ = in_.tellg();
    }
    bool frame(double t, Image& out) override {
        const long want = static_cast<long>(std::floor(t * fps_));
        if (want == shown_) return false;
        std::string line;
        if (!std::getline(in_, line)) { // loop
            in_.clear();
            in_.seekg(data_start_);
            if (!std::getline(in_, line)) throw std::runtime_error(path_ + ": no frames");
        }
        if (line.rfind("FRAME", 0) != 0) throw std::runtime_error(path_ + ": expected FRAME, got '" + line.substr(0, 20) + "'");
        const size_t ys = static_cast<size_t>(w_) * h_, cs = static_cast<size_t>((w_ + 1) / 2) * ((h_ + 1) / 2);
        buf_.resize(ys + 2 * cs);
        if (!in_.read(reinterpret_cast<char*>(buf_.data()), static_cast<std::streamsize>(buf_.size())))
            throw std::runtime_error(path_ + ": truncated frame");
        decode_i420(buf_.data(), w_, h_, out);
        shown_ = want;
        return true;
    }
    std::string describe() const override { return "y4m:" + path_; }

private:
    std::string path_;
    std::ifstream in_;
    std::streampos data_start_;
    int w_ = 0, h_ = 0;
    double fps_ = 25;
    long shown_ = -1;
    std::vector<uint8_t> buf_;
};

// V4L2 capture, YUYV at the driver's default size, read() I/O (the simplest
// path every capture driver offers). Untested here: no camera on this machine.
class V4l2Camera final : public VideoSource {
public:
    explicit V4l2Camera(const std::string& dev) : dev_(dev) {
        fd_ = ::open(dev.c_str(), O_RDWR | O_NONBLOCK);
        if (fd_ < 0) throw std::runtime_error("cannot open camera " + dev + ": " + std::strerror(errno));
        v4l2_format f{};
        f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        f.fmt.pix.width = 640;
        f.fmt.pix.height = 480;
        f.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
        f.fmt.pix.field = V4L2_FIELD_NONE;
        if (ioctl(fd_, VIDIOC_S_FMT, &f) < 0 || f.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV) {
            ::close(fd_);
            throw std::runtime_error(dev + ": the camera does not offer YUYV capture");
        }
        w_ = static_cast<int>(f.fmt.pix.width);
        h_ = static_cast<int>(f.fmt.pix.height);
        stride_ = std::max<size_t>(f.fmt.pix.bytesperline, static_cast<size_t>(w_) * 2);
        buf_.resize(std::max<size_t>(f.fmt.pix.sizeimage, stride_ * h_));
    }
    ~V4l2Camera() override { ::close(fd_); }
    V4l2Camera(const V4l2Camera&) = delete;
    V4l2Camera& operator=(const V4l2Camera&) = delete;
    bool frame(double, Image& out) override {
        const ssize_t n = ::read(fd_, buf_.data(), buf_.size());
        if (n < static_cast<ssize_t>(stride_ * h_)) return false; // no new frame yet (non-blocking)
        decode_yuyv(buf_.data(), w_, h_, stride_, out);
        return true;
    }
    std::string describe() const override { return "v4l2:" + dev_; }

private:
    std::string dev_;
    int fd_ = -1, w_ = 0, h_ = 0;
    size_t stride_ = 0;
    std::vector<uint8_t> buf_;
};

} // namespace

std::unique_ptr<VideoSource> make_video_source(const std::string& spec, KeyColour key) {
    if (spec == "test") return std::make_unique<TestSequence>(key);
    if (spec.rfind("y4m:", 0) == 0) return std::make_unique<Y4mFile>(spec.substr(4));
    if (spec.rfind("v4l2:", 0) == 0) return std::make_unique<V4l2Camera>(spec.substr(5));
    throw std::runtime_error("--video must be test, y4m:FILE or v4l2:DEVICE (got '" + spec + "')");
}

SelfView::SelfView(const KeyParams& p) : p_(p), prog_(make_program(kFullscreenVs, kChromaKeyFs, "chroma_key")) {}

SelfView::SelfView(const std::string& spec, KeyColour key) : SelfView(default_key(key)) {
    src_ = make_video_source(spec, key);
}

void SelfView::update(double t) {
    if (src_ && src_->frame(t, frame_)) key(frame_);
}

void SelfView::key(const Image& f) {
    if (video_.width() != f.width || video_.height() != f.height) {
        video_ = Texture2D(f.width, f.height, GL_RGBA16F);
        keyed_ = Texture2D(f.width, f.height, GL_RGBA8);
        keyed_fb_ = Framebuffer(&keyed_, nullptr, nullptr);
        aspect_ = static_cast<float>(f.width) / static_cast<float>(f.height);
    }
    glBindTexture(GL_TEXTURE_2D, video_.id());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, f.width, f.height, GL_RGB, GL_FLOAT, f.rgb.data());
    keyed_fb_.bind();
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glUseProgram(prog_.id());
    video_.bind(0);
    glUniform1i(uniform(prog_, "u_video"), 0);
    const float s = p_.drape.r + p_.drape.g + p_.drape.b;
    glUniform2f(uniform(prog_, "u_drape_chroma"), p_.drape.r / s, p_.drape.g / s);
    glUniform1f(uniform(prog_, "u_t0"), p_.t0);
    glUniform1f(uniform(prog_, "u_t1"), p_.t1);
    glUniform1i(uniform(prog_, "u_key_channel"), p_.key == KeyColour::Blue ? 2 : 1);
    tri_.draw();
    gl_check("SelfView::key");
}

} // namespace fovea::render
