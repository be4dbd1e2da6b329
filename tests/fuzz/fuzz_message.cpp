// The protocol decoder: any bytes must either decode into an Envelope whose every field can be
// read (the whole message is walked, as a pretty-printer does, and each kind goes through the
// conversions the peers use), or be refused with DecodeError.
#include <capnp/pretty-print.h>

#include "k10/message_codec.hpp"

namespace {

using Body = k10::proto::Envelope::Body;

void useBody(Body::Reader body) {
    switch (body.which()) {
    case Body::TILE_JOBS:
        for (auto job : body.getTileJobs().getJobs()) {
            (void)k10::readView(job.getView());
            (void)k10::readRect(job.getRect());
            (void)k10::fromProto(job.getMode());
        }
        break;
    case Body::TILE_RESULTS:
        for (auto r : body.getTileResults().getResults()) {
            (void)k10::readRect(r.getRect());
            (void)r.getPixels().size();
        }
        break;
    case Body::FRAME_REQUEST:
        (void)k10::readView(body.getFrameRequest().getView());
        (void)k10::fromProto(body.getFrameRequest().getMode());
        break;
    default:
        break;
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        k10::IncomingMessage in(data, size, k10::DecodeLimits{});
        k10::guardDecode([&] {
            (void)capnp::prettyPrint(in.envelope()).flatten();
            useBody(in.envelope().getBody());
            return 0;
        });
    } catch (const k10::DecodeError&) {
    }
    return 0;
}
