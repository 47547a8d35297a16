// Small RAII wrappers and helpers over raw GL objects. Errors throw
// std::runtime_error with the name of the step that failed.
#pragma once

#include "gl.h"

#include <string>
#include <utility>

namespace fovea::render {

// Throws if glGetError() reports anything; `where` names the step.
void gl_check(const char* where);
const char* gl_error_name(GLenum e);

template <void (*Del)(GLuint)>
class GlHandle {
public:
    GlHandle() = default;
    explicit GlHandle(GLuint id) : id_(id) {}
    ~GlHandle() { reset(); }
    GlHandle(GlHandle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
    GlHandle& operator=(GlHandle&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = std::exchange(o.id_, 0);
        }
        return *this;
    }
    GlHandle(const GlHandle&) = delete;
    GlHandle& operator=(const GlHandle&) = delete;
    GLuint id() const { return id_; }
    void reset() {
        if (id_) Del(id_);
        id_ = 0;
    }

private:
    GLuint id_ = 0;
};

void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_buffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_program(GLuint id);

using Buffer = GlHandle<delete_buffer>;
using VertexArray = GlHandle<delete_vertex_array>;
using Program = GlHandle<delete_program>;

Buffer make_buffer();
VertexArray make_vertex_array();

// Compiles and links; the error carries `name` and the GLSL log.
Program make_program(const char* vs, const char* fs, const std::string& name);
GLint uniform(const Program& p, const char* name);

class Texture2D {
public:
    Texture2D() = default;
    // internal: e.g. GL_RGBA16F, GL_R32F, GL_DEPTH_COMPONENT32F. Linear filtering, clamp.
    // mipmapped: allocate the full mip chain (trilinear minification).
    Texture2D(int w, int h, GLenum internal, GLenum filter = GL_LINEAR, bool mipmapped = false);
    GLuint id() const { return tex_.id(); }
    int width() const { return w_; }
    int height() const { return h_; }
    void bind(int unit) const;

private:
    GlHandle<delete_texture> tex_;
    int w_ = 0, h_ = 0;
};

// Framebuffer with up to two colour attachments and an optional depth texture.
class Framebuffer {
public:
    Framebuffer() = default;
    Framebuffer(const Texture2D* c0, const Texture2D* c1, const Texture2D* depth);
    void bind() const;
    GLuint id() const { return fbo_.id(); }
    int width() const { return w_; }
    int height() const { return h_; }

private:
    GlHandle<delete_framebuffer> fbo_;
    int w_ = 0, h_ = 0;
};

// Vertex shader shared by all full-screen passes (one triangle from
// gl_VertexID); exposes `uv` in [0,1].
extern const char* const kFullscreenVs;

// Draws one full-screen triangle with whatever program is bound.
class FullscreenTriangle {
public:
    FullscreenTriangle();
    void draw() const;

private:
    VertexArray vao_;
};

} // namespace fovea::render
