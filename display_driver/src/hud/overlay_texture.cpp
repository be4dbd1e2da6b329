#include "overlay_texture.hpp"

#define GLFW_INCLUDE_GLEXT
#include <GLFW/glfw3.h>
#include <spdlog/spdlog.h>
#include <type_traits>

namespace k10 {

namespace {

// Core in OpenGL 3.0 and ARB_framebuffer_object, not in the 2.1 ABI: loaded at run time.
struct FramebufferFunctions {
    PFNGLGENFRAMEBUFFERSPROC genFramebuffers = nullptr;
    PFNGLDELETEFRAMEBUFFERSPROC deleteFramebuffers = nullptr;
    PFNGLBINDFRAMEBUFFERPROC bindFramebuffer = nullptr;
    PFNGLFRAMEBUFFERTEXTURE2DPROC framebufferTexture2D = nullptr;
    PFNGLCHECKFRAMEBUFFERSTATUSPROC checkFramebufferStatus = nullptr;
    PFNGLBLENDFUNCSEPARATEPROC blendFuncSeparate = nullptr;

    bool load() {
        if (!glfwExtensionSupported("GL_ARB_framebuffer_object"))
            return false;
        auto get = [](auto& fn, const char* name) {
            fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(glfwGetProcAddress(name));
            return fn != nullptr;
        };
        return get(genFramebuffers, "glGenFramebuffers") &&
               get(deleteFramebuffers, "glDeleteFramebuffers") &&
               get(bindFramebuffer, "glBindFramebuffer") &&
               get(framebufferTexture2D, "glFramebufferTexture2D") &&
               get(checkFramebufferStatus, "glCheckFramebufferStatus") &&
               get(blendFuncSeparate, "glBlendFuncSeparate");
    }
};

FramebufferFunctions gl;

} // namespace

OverlayTexture::OverlayTexture() {
    available_ = gl.load();
    if (!available_)
        spdlog::info("no framebuffer objects: the HUD is drawn on every frame");
}

OverlayTexture::~OverlayTexture() {
    release();
}

void OverlayTexture::release() {
    if (fbo_)
        gl.deleteFramebuffers(1, &fbo_);
    if (texture_)
        glDeleteTextures(1, &texture_);
    fbo_ = texture_ = 0;
    width_ = height_ = 0;
}

void OverlayTexture::begin(int width, int height, const PixelRect& drawn) {
    if (!available_)
        return;
    bool whole = false;
    if (width != width_ || height != height_ || !fbo_) {
        whole = true;
        release();
        glGenTextures(1, &texture_);
        glBindTexture(GL_TEXTURE_2D, texture_);
        // Nearest: the quad covers whole pixels, each texel lands on its own pixel.
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                     nullptr);
        gl.genFramebuffers(1, &fbo_);
        gl.bindFramebuffer(GL_FRAMEBUFFER, fbo_);
        gl.framebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
        const GLenum status = gl.checkFramebufferStatus(GL_FRAMEBUFFER);
        gl.bindFramebuffer(GL_FRAMEBUFFER, 0);
        if (status != GL_FRAMEBUFFER_COMPLETE) {
            spdlog::warn("HUD framebuffer incomplete (status {:#x}): the HUD is drawn on every "
                         "frame",
                         status);
            release();
            available_ = false;
            return;
        }
        width_ = width;
        height_ = height;
    }
    gl.bindFramebuffer(GL_FRAMEBUFFER, fbo_);
    // Only what the last drawing covered is cleared: the rest is transparent already (a whole
    // clear of a 1080p texture costs llvmpipe more than the HUD's own triangles).
    glPushAttrib(GL_COLOR_BUFFER_BIT | GL_SCISSOR_BIT);
    if (whole) {
        glDisable(GL_SCISSOR_TEST);
    } else {
        if (drawn.empty()) {
            glPopAttrib();
            return;
        }
        glEnable(GL_SCISSOR_TEST);
        glScissor(drawn.x0, height_ - drawn.y1, drawn.x1 - drawn.x0, drawn.y1 - drawn.y0);
    }
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT);
    glPopAttrib();
}

void OverlayTexture::end() {
    if (available_)
        gl.bindFramebuffer(GL_FRAMEBUFFER, 0);
}

void OverlayTexture::premultipliedBlend() {
    if (gl.blendFuncSeparate)
        gl.blendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
}

void OverlayTexture::composite(const PixelRect& r) const {
    if (!available_ || !texture_ || r.empty())
        return;
    glPushAttrib(GL_ENABLE_BIT | GL_COLOR_BUFFER_BIT | GL_TEXTURE_BIT | GL_TRANSFORM_BIT |
                 GL_VIEWPORT_BIT | GL_CURRENT_BIT);
    glViewport(0, 0, width_, height_);
    glMatrixMode(GL_PROJECTION);
    glPushMatrix();
    glLoadIdentity();
    glOrtho(0, width_, 0, height_, -1, 1); // GL's rows: 0 at the bottom
    glMatrixMode(GL_MODELVIEW);
    glPushMatrix();
    glLoadIdentity();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_LIGHTING);
    glDisable(GL_SCISSOR_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); // premultiplied over
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    const float w = float(width_), h = float(height_);
    const float x0 = float(r.x0), x1 = float(r.x1);
    const float y0 = h - float(r.y1), y1 = h - float(r.y0);
    glBegin(GL_QUADS);
    glTexCoord2f(x0 / w, y0 / h), glVertex2f(x0, y0);
    glTexCoord2f(x1 / w, y0 / h), glVertex2f(x1, y0);
    glTexCoord2f(x1 / w, y1 / h), glVertex2f(x1, y1);
    glTexCoord2f(x0 / w, y1 / h), glVertex2f(x0, y1);
    glEnd();
    glMatrixMode(GL_PROJECTION);
    glPopMatrix();
    glMatrixMode(GL_MODELVIEW);
    glPopMatrix();
    glPopAttrib();
}

} // namespace k10
