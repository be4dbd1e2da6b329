// The protocol decoder: any bytes must either decode into an Envelope whose every pointer can be
// followed (totalSize() walks the whole message within the traversal limit) and whose fields go
// through the conversions the peers use, or be refused with DecodeError. Lists longer than the
// peers accept (64 jobs or results: they refuse longer ones before reading them) are not
// walked element by element; a pretty-printer's walk was tried first and is too slow on lists
// of empty structs, which cost no traversal words.
#include "k10/net/message_codec.hpp"

namespace {

using Body = k10::proto::Envelope::Body;

constexpr unsigned kPeerListLimit = 64;

void useBody(Body::Reader body) {
    switch (body.which()) {
    case Body::TILE_JOBS:
        if (body.getTileJobs().getJobs().size() > kPeerListLimit)
            break;
        for (auto job : body.getTileJobs().getJobs()) {
            (void)k10::readView(job.getView());
            (void)k10::readRect(job.getRect());
            (void)k10::fromProto(job.getMode());
        }
        break;
    case Body::TILE_RESULTS:
        if (body.getTileResults().getResults().size() > kPeerListLimit)
            break;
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
            (void)in.envelope().totalSize();
            useBody(in.envelope().getBody());
            return 0;
        });
    } catch (const k10::DecodeError&) {
    }
    return 0;
}
