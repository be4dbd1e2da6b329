#include "k10/net/messaging.hpp"

#include <algorithm>
#include <ctime>
#include <malloc.h>
#include <poll.h>
#include <stdexcept>
#include <unistd.h>


namespace k10 {

void configureSocket(zmq::socket_t& socket, bool router) {
    socket.set(zmq::sockopt::linger, 0);
    socket.set(zmq::sockopt::maxmsgsize, kZmqMaxMessageBytes);
    if (router) {
        socket.set(zmq::sockopt::router_mandatory, 1);
        socket.set(zmq::sockopt::sndhwm, 200000);
        socket.set(zmq::sockopt::rcvhwm, 200000);
    } else {
        socket.set(zmq::sockopt::sndhwm, 10000);
        socket.set(zmq::sockopt::rcvhwm, 200000);
    }
}

std::optional<Received> receiveMessage(zmq::socket_t& socket, bool router) {
    Received r;
    zmq::message_t first;
    if (!socket.recv(first, zmq::recv_flags::dontwait))
        return std::nullopt;
    bool more = first.more();
    if (router) {
        r.peer = first.to_string();
        if (more) {
            (void)socket.recv(r.body); // the rest of a multipart message is already here
            more = r.body.more();
        }
    } else {
        r.body = std::move(first);
    }
    // Under CURVE the ZAP handler's user id rides on every frame of the connection.
    if (const char* uid = zmq_msg_gets(router ? first.handle() : r.body.handle(), "User-Id"))
        r.userId = uid;
    while (more) {
        zmq::message_t extra;
        (void)socket.recv(extra);
        more = extra.more();
        ++r.extraFrames;
    }
    return r;
}

bool sendMessage(zmq::socket_t& socket, const std::string& peer, zmq::message_t&& body) {
    try {
        zmq::message_t id(peer.data(), peer.size());
        if (!socket.send(id, zmq::send_flags::sndmore | zmq::send_flags::dontwait))
            return false;
        return bool(socket.send(body, zmq::send_flags::dontwait));
    } catch (const zmq::error_t& e) {
        if (e.num() == EHOSTUNREACH || e.num() == EAGAIN)
            return false;
        throw;
    }
}

bool sendMessage(zmq::socket_t& socket, zmq::message_t&& body) {
    try {
        return bool(socket.send(body, zmq::send_flags::dontwait));
    } catch (const zmq::error_t& e) {
        if (e.num() == EAGAIN)
            return false;
        throw;
    }
}

size_t SocketWaiter::add(zmq::socket_t& socket, bool router) {
    if (entries_.size() >= kMaxSockets)
        throw std::logic_error("SocketWaiter: too many sockets");
    entries_.push_back({&socket, router, int(socket.get(zmq::sockopt::fd))});
    return entries_.size() - 1;
}

std::optional<Received> SocketWaiter::receive(size_t i) {
    Entry& e = entries_[i];
    auto r = receiveMessage(*e.socket, e.router);
    if (r) {
        e.settled = false; // more may be waiting
    } else {
        // The failed receive processed every pending command, so from now on new input raises
        // the descriptor again.
        e.settled = true;
        e.fired = false;
    }
    return r;
}

bool SocketWaiter::allSettled() const {
    for (const Entry& e : entries_)
        if (!e.settled)
            return false;
    return true;
}

void SocketWaiter::wait(std::chrono::microseconds timeout) {
    if (!allSettled()) {
        for (Entry& e : entries_)
            e.fired = false;
        return;
    }
    pollfd fds[kMaxSockets];
    size_t n = entries_.size();
    for (size_t i = 0; i < n; ++i)
        fds[i] = {entries_[i].fd, POLLIN, 0};
    int64_t us = std::max<int64_t>(0, timeout.count());
    timespec ts{time_t(us / 1000000), long(us % 1000000) * 1000};
    int rc = ::ppoll(fds, nfds_t(n), &ts, nullptr); // microseconds, not poll(2)'s milliseconds
    for (size_t i = 0; i < n; ++i)
        entries_[i].fired = rc > 0 && (fds[i].revents & (POLLIN | POLLERR | POLLHUP)) != 0;
    // rc < 0 is EINTR (a signal): the caller checks its stop flag and comes back.
}

void keepFreedMessageMemory() {
    mallopt(M_TRIM_THRESHOLD, 64 << 20); // setting it also stops glibc's dynamic adjustment
    mallopt(M_MMAP_THRESHOLD, 32 << 20); // glibc's maximum
}

std::string processName() {
    char host[256] = {0};
    if (gethostname(host, sizeof(host) - 1) != 0)
        host[0] = '?';
    return std::string(host) + ":" + std::to_string(getpid());
}

uint64_t steadyMicros() {
    return uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count());
}

} // namespace k10
