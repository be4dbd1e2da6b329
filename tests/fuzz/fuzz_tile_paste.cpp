// The display's tile paste: a frame size from the first 4 bytes, then either a TileResults
// message (decoded and pasted as the display does) or, when the bytes do not decode, a raw
// rectangle (16 bytes) and its pixels. A paste must succeed only for a tile inside the frame
// with exactly its pixel count, and must never write outside the canvas.
#include <cstring>

#include "k10/display/frame_canvas.hpp"
#include "k10/net/message_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 4)
        return 0;
    const int width = 1 + ((data[0] | data[1] << 8) % 512),
              height = 1 + ((data[2] | data[3] << 8) % 512);
    k10::FrameCanvas canvas;
    if (!canvas.start(width, height, 1))
        __builtin_trap();
    data += 4;
    size -= 4;
    auto check = [&](const k10::TileRect& r, const uint8_t* px, size_t bytes) {
        const bool fits =
            r.fitsIn(width, height) && bytes == size_t(3) * size_t(r.width) * size_t(r.height);
        const uint32_t before = canvas.received();
        if (canvas.paste(r, px, bytes) != fits || canvas.received() != before + (fits ? 1 : 0))
            __builtin_trap();
    };
    try {
        k10::IncomingMessage in(data, size, k10::DecodeLimits{});
        k10::guardDecode([&] {
            auto body = in.envelope().getBody();
            // The server sends at most 64 results a message; longer lists are not walked.
            if (body.which() == k10::proto::Envelope::Body::TILE_RESULTS &&
                body.getTileResults().getResults().size() <= 64)
                for (auto t : body.getTileResults().getResults()) {
                    auto px = t.getPixels();
                    check(k10::readRect(t.getRect()), px.begin(), px.size());
                }
            return 0;
        });
        return 0;
    } catch (const k10::DecodeError&) {
    }
    if (size < 16)
        return 0;
    k10::TileRect r;
    std::memcpy(&r.x0, data, 4);
    std::memcpy(&r.y0, data + 4, 4);
    std::memcpy(&r.width, data + 8, 4);
    std::memcpy(&r.height, data + 12, 4);
    check(r, data + 16, size - 16);
    return 0;
}
