#pragma once
// A window-sized RGBA texture that the HUD is drawn into through a framebuffer object and that
// is then composited over the picture as one textured quad: the HUD's many small blended
// triangles (glyphs, frames, plots) are rasterised only when it changes, not on every frame.
// The texture holds premultiplied colour (drawn with premultipliedBlend()), so compositing it
// gives the picture the HUD would have been drawn over directly, up to 8-bit rounding.
// OpenGL 2.1 with ARB_framebuffer_object (Mesa's llvmpipe has it); without it, available() is
// false and the HUD draws directly.

namespace k10 {

// Framebuffer pixels, y down from the top (as ImGui's coordinates), [x0, x1) x [y0, y1).
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};

class OverlayTexture {
  public:
    // Needs the current GL context (loads the framebuffer functions through GLFW).
    OverlayTexture();
    ~OverlayTexture();
    OverlayTexture(const OverlayTexture&) = delete;
    OverlayTexture& operator=(const OverlayTexture&) = delete;

    bool available() const { return available_; }
    // Makes the texture (sized width x height, cleared to transparent) the render target;
    // `drawn` is what the last drawing into it covered (all else is transparent).
    void begin(int width, int height, const PixelRect& drawn);
    // Back to the window's framebuffer.
    void end();
    // Draws `rect` of the texture over the current framebuffer at the same place.
    void composite(const PixelRect& rect) const;
    // The blend state for drawing into the texture: colour over as usual, and alpha kept as
    // coverage (1 - prod(1 - a)), so the texture holds premultiplied colour.
    static void premultipliedBlend();

  private:
    void release();
    bool available_ = false;
    unsigned fbo_ = 0, texture_ = 0;
    int width_ = 0, height_ = 0;
};

} // namespace k10
