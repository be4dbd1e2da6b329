#include "k10/net/message_codec.hpp"

#include <algorithm>
#include <bit>
#include <capnp/serialize.h>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <kj/exception.h>
#include <new>

#include "k10/view/camera.hpp"

namespace k10 {

namespace {
capnp::word* zeroedWords(size_t n) {
    auto* p = static_cast<capnp::word*>(std::calloc(n, sizeof(capnp::word)));
    if (!p)
        throw std::bad_alloc();
    return p;
}
void freeBuffer(void* data, void*) {
    std::free(data);
}
} // namespace

ZmqMessageBuilder::ZmqMessageBuilder(unsigned firstSegmentWords)
    : buffer_(zeroedWords(size_t(firstSegmentWords) + 1)), firstWords_(firstSegmentWords) {}

ZmqMessageBuilder::~ZmqMessageBuilder() noexcept(false) {
    // Segment memory is not touched by the base class's destructor: buffer_ may belong to
    // ZeroMQ by now (nullptr then).
    std::free(buffer_);
    for (capnp::word* p : more_)
        std::free(p);
}

kj::ArrayPtr<capnp::word> ZmqMessageBuilder::allocateSegment(unsigned minimumSize) {
    if (!firstGiven_ && minimumSize <= firstWords_) {
        firstGiven_ = true;
        allocatedWords_ = firstWords_;
        return kj::arrayPtr(buffer_ + 1, firstWords_);
    }
    firstGiven_ = true;
    // Grow like capnp's GROW_HEURISTICALLY: each new segment as big as all before it.
    size_t words = std::max<size_t>({minimumSize, allocatedWords_, 1024});
    more_.push_back(zeroedWords(words));
    allocatedWords_ += words;
    return kj::arrayPtr(more_.back(), words);
}

zmq::message_t ZmqMessageBuilder::release() {
    auto segments = getSegmentsForOutput();
    if (segments.size() == 1 && segments[0].begin() == buffer_ + 1 && buffer_) {
        // Segment table of a one-segment message: (segment count - 1) = 0, then its size.
        uint32_t table[2] = {0, uint32_t(segments[0].size())};
        static_assert(std::endian::native == std::endian::little, "Cap'n Proto's wire order");
        std::memcpy(buffer_, table, sizeof(table));
        size_t bytes = (1 + segments[0].size()) * sizeof(capnp::word);
        zmq::message_t msg(buffer_, bytes, freeBuffer, nullptr);
        buffer_ = nullptr; // ZeroMQ frees it once sent
        return msg;
    }
    size_t bytes = capnp::computeSerializedSizeInWords(segments) * sizeof(capnp::word);
    zmq::message_t msg(bytes);
    kj::ArrayOutputStream out(kj::arrayPtr(static_cast<kj::byte*>(msg.data()), bytes));
    capnp::writeMessage(out, segments);
    return msg;
}

OutgoingMessage::OutgoingMessage(unsigned firstSegmentWords)
    : builder_(firstSegmentWords), root_(builder_.initRoot<proto::Envelope>()) {
    root_.setVersion(proto::PROTOCOL_VERSION);
}

zmq::message_t OutgoingMessage::toZmq() {
    return builder_.release();
}

size_t OutgoingMessage::sizeInBytes() {
    return capnp::computeSerializedSizeInWords(builder_) * 8;
}

IncomingMessage::IncomingMessage(const void* data, size_t size, const DecodeLimits& limits) {
    init(data, size, limits);
}

void IncomingMessage::init(const void* data, size_t size, const DecodeLimits& limits) {
    if (size == 0)
        throw DecodeError("empty message");
    if (size > limits.maxBytes)
        throw DecodeError("oversized message: " + std::to_string(size) + " bytes > limit " +
                          std::to_string(limits.maxBytes));
    if (size % sizeof(capnp::word) != 0)
        throw DecodeError("truncated message: " + std::to_string(size) +
                          " bytes is not a whole number of words");
    // ZeroMQ buffers are not guaranteed to be 8-byte aligned: copy only when they are not.
    kj::ArrayPtr<const capnp::word> view;
    if (reinterpret_cast<uintptr_t>(data) % alignof(capnp::word) == 0) {
        view = kj::arrayPtr(static_cast<const capnp::word*>(data), size / sizeof(capnp::word));
    } else {
        words_ = kj::heapArray<capnp::word>(size / sizeof(capnp::word));
        std::memcpy(words_.begin(), data, size);
        view = words_.asPtr();
    }
    capnp::ReaderOptions options;
    options.traversalLimitInWords =
        limits.traversalWords ? limits.traversalWords : 2 * (limits.maxBytes / 8) + 64;
    options.nestingLimit = limits.nestingLimit;
    guardDecode([&] {
        reader_ = kj::heap<capnp::FlatArrayMessageReader>(view, options);
        root_ = reader_->getRoot<proto::Envelope>();
        return 0;
    });
    uint32_t version = root_.getVersion();
    if (version != proto::PROTOCOL_VERSION)
        throw DecodeError("wrong protocol version " + std::to_string(version) + " (expected " +
                          std::to_string(proto::PROTOCOL_VERSION) + ")");
    auto which = guardDecode([&] { return root_.getBody().which(); });
    if (unsigned(which) > unsigned(proto::Envelope::Body::JOBS_DROPPED))
        throw DecodeError("unknown message type " + std::to_string(unsigned(which)));
}

IncomingMessage::IncomingMessage(zmq::message_t&& msg, const DecodeLimits& limits)
    : owned_(std::move(msg)) {
    init(owned_.data(), owned_.size(), limits);
}

void rethrowKjAsDecodeError() {
    try {
        throw;
    } catch (const kj::Exception& e) {
        throw DecodeError(std::string("undecodable message: ") + e.getDescription().cStr());
    } catch (const std::out_of_range& e) {
        throw DecodeError(std::string("undecodable message: ") + e.what());
    }
}

const char* bodyName(proto::Envelope::Body::Which which) {
    using B = proto::Envelope::Body;
    switch (which) {
    case B::CLIENT_HELLO:
        return "clientHello";
    case B::WELCOME:
        return "welcome";
    case B::MODEL_REQUEST:
        return "modelRequest";
    case B::MODEL_CHUNK:
        return "modelChunk";
    case B::CLIENT_READY:
        return "clientReady";
    case B::TILE_JOBS:
        return "tileJobs";
    case B::TILE_RESULTS:
        return "tileResults";
    case B::HEARTBEAT:
        return "heartbeat";
    case B::BYE:
        return "bye";
    case B::FRAME_REQUEST:
        return "frameRequest";
    case B::FRAME_STARTED:
        return "frameStarted";
    case B::FRAME_REJECTED:
        return "frameRejected";
    case B::FRAME_STATS:
        return "frameStats";
    case B::DISPLAY_HELLO:
        return "displayHello";
    case B::SERVER_INFO:
        return "serverInfo";
    case B::REJECT:
        return "reject";
    case B::CANCEL_JOBS:
        return "cancelJobs";
    case B::JOBS_DROPPED:
        return "jobsDropped";
    }
    return "unknown";
}

void writeView(proto::View::Builder out, const ViewSpec& view) {
    out.setAzimuthDeg(view.azimuthDeg);
    out.setElevationDeg(view.elevationDeg);
    out.setDistance(view.distance);
    out.setPanX(view.panX);
    out.setPanY(view.panY);
    out.setUp(uint8_t(view.up));
    out.setRollDeg(view.rollDeg);
}

ViewSpec readView(proto::View::Reader in) {
    ViewSpec v{in.getAzimuthDeg(), in.getElevationDeg(), in.getDistance(), in.getPanX(),
               in.getPanY()};
    if (in.getUp() >= kUpAxisCount)
        throw DecodeError("view up axis " + std::to_string(in.getUp()) + " out of range");
    v.up = UpAxis(in.getUp());
    v.rollDeg = in.getRollDeg();
    if (!std::isfinite(v.azimuthDeg) || !std::isfinite(v.elevationDeg) ||
        !std::isfinite(v.distance) || !std::isfinite(v.panX) || !std::isfinite(v.panY) ||
        !std::isfinite(v.rollDeg))
        throw DecodeError("view has a non-finite value");
    if (std::fabs(v.panX) > kMaxPan || std::fabs(v.panY) > kMaxPan)
        throw DecodeError("view pan out of range");
    if (v.distance <= 0 || v.distance > 1e6)
        throw DecodeError("view distance " + std::to_string(v.distance) + " out of range");
    if (std::fabs(v.elevationDeg) >= 90.0)
        throw DecodeError("view elevation " + std::to_string(v.elevationDeg) + " out of range");
    return v;
}

namespace {
uint32_t packRgb(const uint8_t* c) {
    return uint32_t(c[0]) << 16 | uint32_t(c[1]) << 8 | uint32_t(c[2]);
}
void unpackRgb(uint32_t v, uint8_t* c) {
    c[0] = uint8_t(v >> 16);
    c[1] = uint8_t(v >> 8);
    c[2] = uint8_t(v);
}
} // namespace

void writeLook(proto::Look::Builder out, const LookSpec& look) {
    out.setAlbedoR(look.albedo.r);
    out.setAlbedoG(look.albedo.g);
    out.setAlbedoB(look.albedo.b);
    out.setBackgroundTop(packRgb(look.backgroundTop));
    out.setBackgroundBottom(packRgb(look.backgroundBottom));
    out.setLight(uint8_t(look.light.kind));
    out.setLightAzimuthDeg(look.light.azimuthDeg);
    out.setLightElevationDeg(look.light.elevationDeg);
    out.setColourBy(uint8_t(look.colourBy));
}

LookSpec readLook(proto::Look::Reader in) {
    LookSpec look;
    look.albedo = {in.getAlbedoR(), in.getAlbedoG(), in.getAlbedoB()};
    for (double c : {look.albedo.r, look.albedo.g, look.albedo.b})
        if (!(c >= 0.0 && c <= 1.0)) // also false for NaN
            throw DecodeError("look: object colour outside [0, 1]");
    if (in.getBackgroundTop() > 0xFFFFFFu || in.getBackgroundBottom() > 0xFFFFFFu)
        throw DecodeError("look: background is not an RGB colour");
    unpackRgb(in.getBackgroundTop(), look.backgroundTop);
    unpackRgb(in.getBackgroundBottom(), look.backgroundBottom);
    if (in.getLight() > uint8_t(LightKind::Direction))
        throw DecodeError("look: unknown light " + std::to_string(in.getLight()));
    look.light.kind = LightKind(in.getLight());
    look.light.azimuthDeg = in.getLightAzimuthDeg();
    look.light.elevationDeg = in.getLightElevationDeg();
    if (!std::isfinite(look.light.azimuthDeg) || !(std::fabs(look.light.elevationDeg) <= 90.0))
        throw DecodeError("look: light direction out of range");
    if (in.getColourBy() > uint8_t(ColourBy::LevelError))
        throw DecodeError("look: unknown colour-by " + std::to_string(in.getColourBy()));
    look.colourBy = ColourBy(in.getColourBy());
    return look;
}

void writeRect(proto::Rect::Builder out, const TileRect& rect) {
    out.setX0(rect.x0);
    out.setY0(rect.y0);
    out.setWidth(rect.width);
    out.setHeight(rect.height);
}

TileRect readRect(proto::Rect::Reader in) {
    return TileRect{in.getX0(), in.getY0(), in.getWidth(), in.getHeight()};
}

proto::RenderMode toProto(RenderMode mode) {
    return mode == RenderMode::Union ? proto::RenderMode::UNION_OF_BALLS : proto::RenderMode::BLEND;
}

RenderMode fromProto(proto::RenderMode mode) {
    switch (mode) {
    case proto::RenderMode::BLEND:
        return RenderMode::Blend;
    case proto::RenderMode::UNION_OF_BALLS:
        return RenderMode::Union;
    }
    throw DecodeError("unknown render mode " + std::to_string(unsigned(mode)));
}

proto::PixelEncoding toProto(TileEncoding encoding) {
    return encoding == TileEncoding::Lz4 ? proto::PixelEncoding::LZ4 : proto::PixelEncoding::RGB8;
}

TileEncoding fromProto(proto::PixelEncoding encoding) {
    switch (encoding) {
    case proto::PixelEncoding::RGB8:
        return TileEncoding::Rgb8;
    case proto::PixelEncoding::LZ4:
        return TileEncoding::Lz4;
    }
    throw DecodeError("unknown pixel encoding " + std::to_string(unsigned(encoding)));
}

std::vector<TileEncoding> readEncodings(capnp::List<proto::PixelEncoding>::Reader list) {
    std::vector<TileEncoding> out;
    // A peer of a later version may offer encodings this one does not know: skip them.
    for (unsigned i = 0; i < list.size() && i < 8; ++i) {
        try {
            TileEncoding e = fromProto(list[i]);
            if (std::find(out.begin(), out.end(), e) == out.end())
                out.push_back(e);
        } catch (const DecodeError&) {
        }
    }
    if (out.empty())
        out.push_back(TileEncoding::Rgb8);
    return out;
}

void writeEncodings(capnp::List<proto::PixelEncoding>::Builder out,
                    const std::vector<TileEncoding>& encodings) {
    for (unsigned i = 0; i < out.size() && i < encodings.size(); ++i)
        out.set(i, toProto(encodings[i]));
}

} // namespace k10
