// Endpoint syntax and the loopback gate (k10/endpoint.hpp).
#include <doctest/doctest.h>
#include <string>
#include <zmq.hpp>

#include "k10/net/endpoint.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {
std::string errorOf(const std::string& text, const EndpointPolicy& policy) {
    try {
        checkEndpoint(text, "--server", policy);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST_CASE("endpoint syntax") {
    Endpoint e = parseEndpoint("tcp://render-head:5599", "--server", false);
    CHECK(e.transport == Endpoint::Transport::Tcp);
    CHECK(e.host == "render-head");
    CHECK(e.port == "5599");
    CHECK(e.zmq == "tcp://render-head:5599");

    e = parseEndpoint("5599", "--clients", true); // a bare port binds every interface
    CHECK(e.zmq == "tcp://*:5599");
    CHECK_FALSE(e.loopback);
    CHECK(parseEndpoint("tcp://*:5599", "--clients", true).host == "*");
    CHECK(parseEndpoint("tcp://127.0.0.1:*", "--clients", true).port == "*");
    CHECK(parseEndpoint("ipc:///tmp/k10.sock", "--server", false).transport ==
          Endpoint::Transport::Ipc);
    CHECK(parseEndpoint("inproc://k10", "--server", false).transport ==
          Endpoint::Transport::Inproc);
    CHECK(parseEndpoint("tcp://127.3.4.5:1", "--server", false).loopback);
    CHECK_FALSE(parseEndpoint("tcp://192.0.2.1:65535", "--server", false).loopback);

    for (const char* bad :
         {"", "5599", "tcp://*:5599", "tcp://:5599", "tcp://host", "tcp://host:", "tcp://host:0",
          "tcp://host:65536", "tcp://host:55x", "tcp://host:*", "tcp://[::1]:5599",
          "tcp://a;b:5599", "udp://host:5599", "ipc://", "inproc://", "host:5599"})
        CHECK_THROWS_AS(parseEndpoint(bad, "--server", false), InputError);
    for (const char* bad : {"0", "65536", "123456", "tcp://*:x", "tcp://*:"})
        CHECK_THROWS_AS(parseEndpoint(bad, "--clients", true), InputError);
}

TEST_CASE("errors name the flag and the endpoint") {
    try {
        parseEndpoint("tcp://host:70000", "--server", false);
        FAIL("accepted");
    } catch (const InputError& e) {
        std::string m = e.what();
        CHECK(m.rfind("--server: ", 0) == 0);
        CHECK(m.find("tcp://host:70000") != std::string::npos);
    }
}

TEST_CASE("beyond loopback only with --insecure") {
    EndpointPolicy connect{.bind = false, .allowRemote = false};
    EndpointPolicy connectInsecure{.bind = false, .allowRemote = true};
    EndpointPolicy bind{.bind = true, .allowRemote = false};
    EndpointPolicy bindInsecure{.bind = true, .allowRemote = true};
    CHECK(errorOf("tcp://127.0.0.1:5555", connect).empty());
    CHECK(errorOf("tcp://localhost:5555", connect).empty());
    CHECK(errorOf("ipc:///tmp/k10.sock", connect).empty());
    CHECK(errorOf("inproc://k10", connect).empty());
    CHECK(errorOf("tcp://127.0.0.1:5555", bind).empty());
    CHECK(errorOf("tcp://lo:5555", bind).empty()); // the loopback interface by name

    std::string refused = errorOf("tcp://192.0.2.7:5555", connect);
    CHECK(refused.find("--insecure") != std::string::npos);
    CHECK(refused.find("tcp://192.0.2.7:5555") != std::string::npos);
    CHECK_FALSE(errorOf("tcp://*:5555", bind).empty());
    CHECK_FALSE(errorOf("5555", bind).empty());
    CHECK_FALSE(errorOf("tcp://0.0.0.0:5555", bind).empty());

    CHECK(errorOf("tcp://192.0.2.7:5555", connectInsecure).empty());
    CHECK(errorOf("tcp://*:5555", bindInsecure).empty());
    CHECK(errorOf("5555", bindInsecure).empty());

    // A bind to a host name binds its address (ZeroMQ does not resolve names for a bind).
    CHECK(checkEndpoint("tcp://localhost:5555", "--clients", bind).zmq == "tcp://127.0.0.1:5555");
}

TEST_CASE("an unknown host is one clear error") {
    // .invalid never resolves (RFC 2606).
    std::string m =
        errorOf("tcp://no-such-host.invalid:5555", {.bind = false, .allowRemote = true});
    CHECK(m.find("cannot resolve host 'no-such-host.invalid'") != std::string::npos);
}

TEST_CASE("a port in use names the flag and the endpoint") {
    zmq::context_t context(1);
    zmq::socket_t first(context, zmq::socket_type::router),
        second(context, zmq::socket_type::router);
    first.set(zmq::sockopt::linger, 0);
    second.set(zmq::sockopt::linger, 0);
    first.bind("tcp://127.0.0.1:*");
    std::string taken = first.get(zmq::sockopt::last_endpoint);
    Endpoint e = checkEndpoint(taken, "--clients", {.bind = true, .allowRemote = false});
    try {
        bindEndpoint(second, e, "--clients");
        FAIL("second bind succeeded");
    } catch (const InputError& err) {
        std::string m = err.what();
        CHECK(m.find("--clients: cannot bind '" + taken + "': the port is already in use") == 0);
    }
}
