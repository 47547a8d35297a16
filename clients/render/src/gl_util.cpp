#include "gl_util.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace fovea::render {

const char* gl_error_name(GLenum e) {
    switch (e) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: return "GL error (unknown code)";
    }
}

void gl_check(const char* where) {
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) throw std::runtime_error(std::string(where) + ": " + gl_error_name(e));
}

void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_program(GLuint id) { glDeleteProgram(id); }

Buffer make_buffer() {
    GLuint id = 0;
    glGenBuffers(1, &id);
    return Buffer(id);
}

VertexArray make_vertex_array() {
    GLuint id = 0;
    glGenVertexArrays(1, &id);
    return VertexArray(id);
}

namespace {

GLuint compile(GLenum type, const char* src, const std::string& name) {
    GLuint s = glCreateShader(type);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(static_cast<size_t>(len) + 1, '\0');
        glGetShaderInfoLog(s, len, nullptr, log.data());
        glDeleteShader(s);
        throw std::runtime_error("shader '" + name + "' (" +
                                 (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                                 ") failed to compile:\n" + log.data());
    }
    return s;
}

} // namespace

Program make_program(const char* vs, const char* fs, const std::string& name) {
    GLuint v = compile(GL_VERTEX_SHADER, vs, name);
    GLuint f = compile(GL_FRAGMENT_SHADER, fs, name);
    GLuint p = glCreateProgram();
    glAttachShader(p, v);
    glAttachShader(p, f);
    glLinkProgram(p);
    glDeleteShader(v);
    glDeleteShader(f);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(static_cast<size_t>(len) + 1, '\0');
        glGetProgramInfoLog(p, len, nullptr, log.data());
        glDeleteProgram(p);
        throw std::runtime_error("program '" + name + "' failed to link:\n" + log.data());
    }
    return Program(p);
}

GLint uniform(const Program& p, const char* name) { return glGetUniformLocation(p.id(), name); }

Texture2D::Texture2D(int w, int h, GLenum internal, GLenum filter, bool mipmapped) : w_(w), h_(h) {
    GLuint id = 0;
    glGenTextures(1, &id);
    tex_ = GlHandle<delete_texture>(id);
    glBindTexture(GL_TEXTURE_2D, id);
    const bool depth = internal == GL_DEPTH_COMPONENT32F || internal == GL_DEPTH_COMPONENT24;
    const GLenum fmt = depth ? GL_DEPTH_COMPONENT
                       : (internal == GL_R32F || internal == GL_R16F || internal == GL_R8) ? GL_RED
                       : (internal == GL_RG16F || internal == GL_RG32F)                    ? GL_RG
                                                                                           : GL_RGBA;
    int levels = 1;
    if (mipmapped)
        while ((std::max(w, h) >> levels) > 0) ++levels;
    for (int l = 0; l < levels; ++l)
        glTexImage2D(GL_TEXTURE_2D, l, static_cast<GLint>(internal), std::max(1, w >> l), std::max(1, h >> l), 0, fmt,
                     depth ? GL_FLOAT : GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, levels - 1);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                    static_cast<GLint>(mipmapped ? GL_LINEAR_MIPMAP_LINEAR : filter));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, static_cast<GLint>(filter));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl_check("create texture");
}

void Texture2D::bind(int unit) const {
    glActiveTexture(GL_TEXTURE0 + static_cast<GLenum>(unit));
    glBindTexture(GL_TEXTURE_2D, tex_.id());
}

Framebuffer::Framebuffer(const Texture2D* c0, const Texture2D* c1, const Texture2D* depth) {
    GLuint id = 0;
    glGenFramebuffers(1, &id);
    fbo_ = GlHandle<delete_framebuffer>(id);
    glBindFramebuffer(GL_FRAMEBUFFER, id);
    const Texture2D* any = c0 ? c0 : depth;
    w_ = any ? any->width() : 0;
    h_ = any ? any->height() : 0;
    GLenum bufs[2] = {GL_NONE, GL_NONE};
    int n = 0;
    if (c0) {
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, c0->id(), 0);
        bufs[n++] = GL_COLOR_ATTACHMENT0;
    }
    if (c1) {
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, c1->id(), 0);
        bufs[n++] = GL_COLOR_ATTACHMENT1;
    }
    if (depth)
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth->id(), 0);
    if (n) glDrawBuffers(n, bufs);
    else glDrawBuffer(GL_NONE);
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) throw std::runtime_error("framebuffer incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
    glViewport(0, 0, w_, h_);
}

const char* const kFullscreenVs = R"(#version 330 core
out vec2 uv;
void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    uv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

FullscreenTriangle::FullscreenTriangle() : vao_(make_vertex_array()) {}

void FullscreenTriangle::draw() const {
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

} // namespace fovea::render
