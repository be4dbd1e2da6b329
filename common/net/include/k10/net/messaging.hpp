#pragma once
// ZeroMQ plumbing shared by the image server, the ray-tracer clients and the display: socket
// set-up with size limits, and sending/receiving Envelope messages (endpoints: endpoint.hpp).
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "k10/net/message_codec.hpp"

namespace k10 {

// Hard cap for ZeroMQ itself (ZMQ_MAXMSGSIZE): a peer sending more is disconnected by libzmq
// before the bytes reach us. Application limits (DecodeLimits) are lower and are logged.
constexpr int64_t kZmqMaxMessageBytes = int64_t(64) << 20;
constexpr int kHeartbeatMs = 1000;
constexpr int kMissedHeartbeats = 3; // this many intervals without a message: the peer is dead
// Tiles a client may hold at once (credits times tiles per credit), so jobs in one message.
constexpr uint32_t kMaxTilesInFlight = 64;

// linger 0, ZMQ_MAXMSGSIZE, and for ROUTER sockets ROUTER_MANDATORY (unroutable sends raise
// instead of vanishing) and a high send watermark (credits bound the queues, not the HWM).
void configureSocket(zmq::socket_t& socket, bool router);

// A received message: the ROUTER routing id (empty on DEALER sockets) and the body frame.
struct Received {
    std::string peer;
    zmq::message_t body;
    std::string userId;     // ZAP user id of the connection ("ROLE:KEY" under CURVE, else empty)
    size_t extraFrames = 0; // frames beyond the expected ones (rejected by callers)
};

// Non-blocking receive of one whole multipart message; nullopt when nothing is waiting.
std::optional<Received> receiveMessage(zmq::socket_t& socket, bool router);

// Sends one body (to `peer` on a ROUTER). Returns false when the peer is unknown or its queue is
// full, so the caller can count it; never blocks.
bool sendMessage(zmq::socket_t& socket, const std::string& peer, zmq::message_t&& body);
bool sendMessage(zmq::socket_t& socket, zmq::message_t&& body);

// An event loop's set of sockets, slept on with one poll(2) over their ZMQ_FD descriptors.
// zmq::poll costs a poll(2) plus, per socket, ZMQ_EVENTS (a getpid(2) and a poll(2)), all of it
// twice when it has to wait; system calls are what tile routing spends its time on (this cut
// them by about an eighth per tile). ZMQ_FD only announces new commands, not pending messages,
// so a socket may be
// slept on only when the last operation on it was a receive that found nothing: a send since
// then may have processed (consumed) the announcement of a message. receive() tracks that;
// callers report every send with touched().
class SocketWaiter {
  public:
    size_t add(zmq::socket_t& socket, bool router); // returns the socket's index
    // The next whole message of socket i, or nullopt (socket i is then settled).
    std::optional<Received> receive(size_t i);
    void touched(size_t i) { entries_[i].settled = false; }
    // Socket i may have input: its descriptor fired in the last wait, or it is not settled.
    bool shouldRead(size_t i) const { return entries_[i].fired || !entries_[i].settled; }
    bool allSettled() const;
    // Sleeps until a descriptor fires or the timeout passes, only if every socket is settled;
    // otherwise returns at once (marking nothing fired), so the caller reads again.
    void wait(int timeoutMs) { wait(std::chrono::microseconds(int64_t(timeoutMs) * 1000)); }
    void wait(std::chrono::microseconds timeout);

  private:
    static constexpr size_t kMaxSockets = 8;
    struct Entry {
        zmq::socket_t* socket;
        bool router;
        int fd;
        bool settled = false, fired = true;
    };
    std::vector<Entry> entries_;
};

// Process-wide allocator setting for programs that pass large messages between threads. ZeroMQ's
// I/O thread frees the buffers another thread allocated (what it sent, and the other way round
// for what it received), and glibc then gives the allocating thread's heap top back to the kernel
// with madvise after nearly every large message: page faults to get it back, and TLB
// shoot-downs across cores (a tenth of all routing CPU in k10-bench-tile-routing). This keeps up
// to 64 MiB of freed memory per heap and serves messages up to 32 MiB from the heaps, not mmap.
void keepFreedMessageMemory();

// "host:pid", for logs and hellos.
std::string processName();

// Microseconds of the steady clock, for heartbeats and timing fields.
uint64_t steadyMicros();

} // namespace k10
