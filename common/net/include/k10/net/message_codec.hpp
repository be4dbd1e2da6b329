#pragma once
// Cap'n Proto framing of the K10 protocol (proto/messages.capnp): one Envelope per ZeroMQ
// message body. Decoding copies into word-aligned memory, enforces size, traversal and nesting
// limits and the protocol version, and reports every problem as a DecodeError, never a crash.
#include <capnp/message.h>
#include <capnp/serialize.h>
#include <cstddef>
#include <cstdint>
#include <kj/io.h>
#include <stdexcept>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "k10/net/tile_codec.hpp"
#include "k10/proto/messages.capnp.h"
#include "k10/view/render_types.hpp"

namespace k10 {

// A message that could not be accepted; what() is a one-line reason for the log.
class DecodeError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct DecodeLimits {
    size_t maxBytes = size_t(8) << 20; // application limit (ZMQ_MAXMSGSIZE is set above it)
    uint64_t traversalWords = 0;       // 0: derived from maxBytes (a message is read at most ~2x)
    int nestingLimit = 16;             // our schema nests 4 deep; 16 leaves room for growth
};

// A Cap'n Proto builder whose first segment sits one word into a buffer ZeroMQ can own: when the
// message fits that segment, release() writes the segment table into the word before it and
// hands the buffer over, so the payload (tile pixels) is not copied a second time.
class ZmqMessageBuilder final : public capnp::MessageBuilder {
  public:
    explicit ZmqMessageBuilder(unsigned firstSegmentWords);
    ~ZmqMessageBuilder() noexcept(false) override;
    kj::ArrayPtr<capnp::word> allocateSegment(unsigned minimumSize) override;
    // The flat message (copied when it spilled into more segments). Call once, last.
    zmq::message_t release();

  private:
    capnp::word* buffer_; // segment table word, then the first segment (zeroed, as capnp needs)
    unsigned firstWords_;
    bool firstGiven_ = false;
    size_t allocatedWords_ = 0;
    std::vector<capnp::word*> more_; // further segments, when the first was too small
};

// An Envelope builder with the version already set.
class OutgoingMessage {
  public:
    // firstSegmentWords: most messages are tiny; a tile result passes its pixel count.
    explicit OutgoingMessage(unsigned firstSegmentWords = 128);
    proto::Envelope::Body::Builder body() { return root_.getBody(); }
    zmq::message_t toZmq(); // the flat message; the builder is spent afterwards
    size_t sizeInBytes();

  private:
    ZmqMessageBuilder builder_;
    proto::Envelope::Builder root_;
};

// A decoded message; envelope() is valid while this object lives and, when the buffer was
// aligned and read in place, while the buffer it was made from lives. Accessing fields may still
// throw kj::Exception on corrupt pointers: callers wrap handling in guardDecode().
class IncomingMessage {
  public:
    IncomingMessage(const void* data, size_t size, const DecodeLimits& limits);
    explicit IncomingMessage(const zmq::message_t& msg, const DecodeLimits& limits = {})
        : IncomingMessage(msg.data(), msg.size(), limits) {}
    // Takes the buffer over (read in place when aligned, else copied), so the message may
    // outlive the caller's zmq::message_t. Not movable: the reader may point into owned_.
    explicit IncomingMessage(zmq::message_t&& msg, const DecodeLimits& limits = {});
    IncomingMessage(IncomingMessage&&) = delete;
    proto::Envelope::Reader envelope() const { return root_; }
    proto::Envelope::Body::Which which() const { return root_.getBody().which(); }

  private:
    void init(const void* data, size_t size, const DecodeLimits& limits);
    zmq::message_t owned_;
    kj::Array<capnp::word> words_;
    kj::Own<capnp::FlatArrayMessageReader> reader_;
    proto::Envelope::Reader root_;
};

// Runs fn, turning Cap'n Proto (kj) exceptions raised while reading fields into DecodeError.
template <class Fn> auto guardDecode(Fn&& fn) -> decltype(fn());
void rethrowKjAsDecodeError(); // implementation detail of guardDecode

const char* bodyName(proto::Envelope::Body::Which which);

// Conversions between the render contract and the wire structs (validating on the way in).
void writeView(proto::View::Builder out, const ViewSpec& view);
ViewSpec readView(proto::View::Reader in); // DecodeError on non-finite or non-positive distance
// The look (absent on the wire: the default look). DecodeError on a colour outside [0, 1], an
// unknown light or a non-finite or out-of-range light direction.
void writeLook(proto::Look::Builder out, const LookSpec& look);
LookSpec readLook(proto::Look::Reader in);
void writeRect(proto::Rect::Builder out, const TileRect& rect);
TileRect readRect(proto::Rect::Reader in);
proto::RenderMode toProto(RenderMode mode);
RenderMode fromProto(proto::RenderMode mode); // DecodeError on an unknown enumerant
proto::PixelEncoding toProto(TileEncoding encoding);
TileEncoding fromProto(proto::PixelEncoding encoding); // DecodeError on an unknown enumerant
// A hello's encodings (unknown enumerants skipped, at most 8 read); empty list: rgb8 only.
std::vector<TileEncoding> readEncodings(capnp::List<proto::PixelEncoding>::Reader list);
void writeEncodings(capnp::List<proto::PixelEncoding>::Builder out,
                    const std::vector<TileEncoding>& encodings);

template <class Fn> auto guardDecode(Fn&& fn) -> decltype(fn()) {
    try {
        return fn();
    } catch (const DecodeError&) {
        throw;
    } catch (...) {
        rethrowKjAsDecodeError();
        throw; // not reached
    }
}

} // namespace k10
