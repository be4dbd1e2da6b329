// k10-bench-tile-routing: the image server's own cost. Scripted clients answer every tile job at
// once (pixels of the right size, no rendering) and a display asks for frame after frame, so the
// measured time is routing only: tiles per second through the server and time per frame.
// Targets (issue 5): >= 50,000 tiles/s, < 2 ms per 64-tile frame; issue 17: >= 60,000 tiles/s
// over tcp and ipc at 64 tiles per frame, camera change -> first tile <= 10 ms (median). Each
// configuration runs with one tile per credit (the routing before issue 17) and with credits that
// carry several quick tiles, side by side in the same run. Besides wall time it prints the
// server thread's CPU time and the whole process's (server, ZeroMQ I/O threads, scripted clients
// and display) per frame: on a loaded machine those vary far less than wall time. Over ipc/tcp
// most of the process's CPU goes to ZeroMQ's I/O threads and system calls, not to the server.
//   k10-bench-tile-routing [--transport ipc,tcp,inproc] [--clients N] [--credits C]
//                          [--tiles-per-credit 1,16] [--render-us U] [--frames F]
//                          [--quick (only the 64-tile 512x512 case)]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <ctime>
#include <deque>
#include <pthread.h>
#include <spdlog/spdlog.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "k10/net/messaging.hpp"
#include "k10/net/tile_results.hpp"
#include "k10/server/image_server.hpp"
#include "k10/util/timer.hpp"

using namespace k10;
using Body = proto::Envelope::Body;

namespace {

struct Job {
    uint64_t frameId;
    uint32_t tileId;
    TileRect rect;
    TileEncoding encoding;
};

// Stand-in pixels that compress like rendered ones (a flat background, a shaded disc), so lz4
// tiles cost the server a real decode when it checks them.
void fillPixels(Pixels& px, const TileRect& r) {
    px.resize(size_t(3) * r.width * r.height);
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            int dx = x - r.width / 2, dy = y - r.height / 2;
            bool in = dx * dx + dy * dy < r.width * r.height / 5;
            uint8_t* p = &px[(size_t(y) * r.width + x) * 3];
            p[0] = in ? uint8_t(90 + ((x * 7 + y * 3) >> 2)) : 25;
            p[1] = in ? uint8_t(80 + ((x * 5 + y * 5) >> 2)) : 25;
            p[2] = in ? uint8_t(70 + ((x * 3 + y * 7) >> 2)) : 30;
        }
}

// Busy for us microseconds (a stand-in for rendering: sleeping would hand the core away).
void spin(double us) {
    if (us <= 0)
        return;
    Timer t;
    while (t.elapsedMs() * 1000 < us) {
    }
}

// Pixels of the right size for each job in hand, sent back at once, grouped into messages by
// the rule k10-raytracer follows (k10::holdResult): here every tile is quick unless --render-us.
void answer(zmq::socket_t& s, const std::vector<Job>& jobs, std::deque<Pixels>& buffers,
            std::deque<Pixels>& encoded, TileResultsBuilder& results, double renderUs,
            std::atomic<uint64_t>& answered) {
    Timer batchAge;
    for (size_t i = 0; i < jobs.size(); ++i) {
        if (results.empty())
            batchAge.reset();
        if (buffers.size() <= results.size())
            buffers.emplace_back();
        if (encoded.size() <= results.size())
            encoded.emplace_back();
        Pixels& pixels = buffers[results.size()];
        Timer t;
        const TileRect& r = jobs[i].rect;
        if (pixels.size() != size_t(3) * r.width * r.height)
            fillPixels(pixels, r);
        spin(renderUs);
        const Pixels* out = &pixels;
        if (jobs[i].encoding != TileEncoding::Rgb8) {
            encodeTile(jobs[i].encoding, pixels.data(), r.width, r.height, encoded[results.size()]);
            out = &encoded[results.size()];
        }
        double ms = t.elapsedMs();
        results.add(jobs[i].frameId, jobs[i].tileId, r, jobs[i].encoding, out->data(), out->size(),
                    ms);
        if (!holdResult(i + 1 < jobs.size(), ms, batchAge.elapsedMs(), results.size(), jobs.size()))
            sendMessage(s, results.take());
        answered++;
    }
}

void fakeClient(zmq::context_t& ctx, const std::string& ep, const std::atomic<bool>& stop,
                int credits, double renderUs, TileEncoding encoding,
                std::atomic<uint64_t>& answered) {
    pthread_setname_np(pthread_self(), "bench-client"); // per-thread figures in perf/top
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    configureSocket(s, false);
    s.connect(ep);
    OutgoingMessage hello;
    auto h = hello.body().initClientHello();
    h.setModelHash("bench");
    h.setMaxInFlight(uint32_t(credits));
    h.setName("bench-client");
    std::vector<TileEncoding> offered{encoding};
    writeEncodings(h.initEncodings(1), offered);
    sendMessage(s, hello.toZmq());
    std::vector<Job> jobs;
    std::deque<Pixels> buffers, encoded;
    TileResultsBuilder results;
    SocketWaiter waiter; // the same event loop as k10-raytracer
    waiter.add(s, false);
    DecodeLimits limits;
    auto lastBeat = std::chrono::steady_clock::now();
    while (!stop) {
        waiter.wait(20);
        // Like k10-raytracer: take every waiting message, then answer the jobs in hand.
        while (auto r = waiter.receive(0)) {
            IncomingMessage in(r->body, limits);
            auto body = in.envelope().getBody();
            if (in.which() == Body::TILE_JOBS)
                for (auto j : body.getTileJobs().getJobs())
                    jobs.push_back({j.getFrameId(), j.getTileId(), readRect(j.getRect()),
                                    fromProto(j.getEncoding())});
        }
        if (!jobs.empty()) {
            answer(s, jobs, buffers, encoded, results, renderUs, answered);
            jobs.clear();
            waiter.touched(0);
        }
        if (std::chrono::steady_clock::now() - lastBeat > std::chrono::milliseconds(500)) {
            lastBeat = std::chrono::steady_clock::now();
            OutgoingMessage hb;
            hb.body().initHeartbeat();
            sendMessage(s, hb.toZmq());
            waiter.touched(0);
        }
    }
}

struct Result {
    double tilesPerS, msPerFrame, medianMs, p95Ms;
    double firstTileMedianMs; // camera change (request sent) -> first tile of the new frame
    uint64_t tiles;
};

// CPU time consumed so far by one thread (the server's), in ms: its own cost, whatever else the
// machine is running.
double threadCpuMs(std::thread& t) {
    clockid_t id;
    if (pthread_getcpuclockid(t.native_handle(), &id) != 0)
        return 0;
    timespec ts{};
    clock_gettime(id, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

// CPU time of the whole process (server, ZeroMQ I/O threads, scripted clients and display), in
// ms: what routing costs the machine, less sensitive to other load than wall time.
double processCpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

Result runFrames(zmq::socket_t& display, SocketWaiter& waiter, int frames, int size) {
    std::vector<double> times, firsts;
    uint64_t tiles = 0;
    DecodeLimits limits;
    limits.maxBytes = size_t(16) << 20;
    Timer total;
    for (int f = 0; f < frames; ++f) {
        Timer t;
        OutgoingMessage m;
        auto r = m.body().initFrameRequest();
        r.setRequestId(uint64_t(f + 1));
        writeView(r.initView(), ViewSpec{double(f), 20, 3});
        r.setWidth(uint32_t(size));
        r.setHeight(uint32_t(size));
        sendMessage(display, m.toZmq());
        waiter.touched(0);
        bool done = false;
        double first = -1;
        while (!done) {
            waiter.wait(1000);
            while (auto msg = waiter.receive(0)) {
                IncomingMessage in(msg->body, limits);
                if (in.which() == Body::SERVER_INFO)
                    continue; // the answer to the hello
                if (in.which() == Body::TILE_RESULTS) {
                    if (first < 0)
                        first = t.elapsedMs();
                    tiles += in.envelope().getBody().getTileResults().getResults().size();
                }
                if (in.which() == Body::FRAME_STATS)
                    done = true;
            }
        }
        times.push_back(t.elapsedMs());
        firsts.push_back(first);
    }
    double ms = total.elapsedMs();
    std::sort(times.begin(), times.end());
    std::sort(firsts.begin(), firsts.end());
    return {tiles / (ms / 1000.0),     ms / frames,
            times[times.size() / 2],   times[size_t(times.size() * 0.95)],
            firsts[firsts.size() / 2], tiles};
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Tile routing through k10's image server with clients that answer at once"};
    int clients = 2, frames = 2000, credits = 3, ioThreads = 2;
    double displayHoldMs = ImageServerOptions{}.displayHoldMs, renderUs = 0;
    std::string transports = "ipc",
                perCredit = "1," + std::to_string(ImageServerOptions{}.maxTilesPerCredit);
    app.add_option("--clients", clients)->capture_default_str();
    app.add_option("--frames", frames)->capture_default_str();
    app.add_option("--credits", credits)->capture_default_str();
    app.add_option("--io-threads", ioThreads, "ZeroMQ I/O threads of the shared context")
        ->capture_default_str();
    app.add_option("--display-hold-ms", displayHoldMs, "the server's --display-hold-ms")
        ->capture_default_str();
    app.add_option("--transport", transports, "inproc, ipc or tcp, or a list: ipc,tcp")
        ->capture_default_str();
    app.add_option("--tiles-per-credit", perCredit,
                   "the server's maxTilesPerCredit values to compare side by side (1: one tile "
                   "per credit, the routing before issue 17)")
        ->capture_default_str();
    app.add_option("--render-us", renderUs, "busy time per tile in the scripted clients")
        ->capture_default_str();
    std::string encodingName = "rgb8";
    app.add_option("--encoding", encodingName,
                   "tile encoding of the scripted clients and display: rgb8 or lz4 (the server "
                   "then decodes every tile to check it)")
        ->capture_default_str();
    bool quick = false;
    app.add_flag("--quick", quick, "only the 64-tile 512x512 configuration");
    // The scripted clients all answer the same bytes, so checked tiles always agree: this
    // measures what the checks cost the routing (second copies, pixels kept for comparison).
    double spotCheck = ImageServerOptions{}.spotCheckShare;
    app.add_option("--spot-check", spotCheck, "the server's --spot-check share")
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    auto parsedEncoding = parseEncoding(encodingName);
    if (!parsedEncoding) {
        std::fprintf(stderr, "k10-bench-tile-routing: --encoding: expected rgb8 or lz4\n");
        return 2;
    }
    TileEncoding encoding = *parsedEncoding;
    pthread_setname_np(pthread_self(), "bench-display");
    keepFreedMessageMemory(); // as k10-image-server, k10-raytracer and k10-display do
    spdlog::set_level(spdlog::level::warn);
    auto split = [](const std::string& text) {
        std::vector<std::string> out;
        for (size_t p = 0; p <= text.size();) {
            size_t q = std::min(text.find(',', p), text.size());
            out.push_back(text.substr(p, q - p));
            p = q + 1;
        }
        return out;
    };

    std::string base = "/tmp/k10-bench-" + std::to_string(getpid());
    for (auto [tile, size, label] : {std::tuple{64, 512, "64 tiles of 64x64 (512x512)"},
                                     {32, 512, "256 tiles of 32x32 (512x512)"},
                                     {16, 128, "64 tiles of 16x16 (128x128)"}}) {
        for (const std::string& transport : split(transports)) {
            for (const std::string& tpc : split(perCredit)) {
                zmq::context_t ctx(ioThreads);
                ImageServerOptions o;
                if (transport == "inproc") {
                    o.clientsEndpoint = "inproc://bench-clients";
                    o.displayEndpoint = "inproc://bench-display";
                } else if (transport == "tcp") {
                    o.clientsEndpoint = "tcp://127.0.0.1:47811";
                    o.displayEndpoint = "tcp://127.0.0.1:47812";
                } else {
                    o.clientsEndpoint = "ipc://" + base + "-c.sock";
                    o.displayEndpoint = "ipc://" + base + "-d.sock";
                }
                o.tileSize = tile;
                o.maxInFlight = credits;
                o.maxTilesPerCredit = std::stoi(tpc);
                o.spotCheckShare = spotCheck;
                o.displayHoldMs = displayHoldMs;
                o.throughputLogSeconds = 1e9;
                ImageServer server(ctx, o);
                std::atomic<bool> stop{false}, stopClients{false};
                std::thread serverThread([&] {
                    pthread_setname_np(pthread_self(), "bench-server");
                    server.run(stop);
                });
                std::atomic<uint64_t> answered{0};
                std::vector<std::thread> workers;
                for (int c = 0; c < clients; ++c)
                    workers.emplace_back(fakeClient, std::ref(ctx), o.clientsEndpoint,
                                         std::cref(stopClients), credits, renderUs, encoding,
                                         std::ref(answered));
                zmq::socket_t display(ctx, zmq::socket_type::dealer);
                configureSocket(display, false);
                display.connect(o.displayEndpoint);
                OutgoingMessage dh; // the display's encodings, as k10-display says them
                auto dhb = dh.body().initDisplayHello();
                dhb.setName("bench-display");
                writeEncodings(dhb.initEncodings(2), {encoding, TileEncoding::Rgb8});
                sendMessage(display, dh.toZmq());
                SocketWaiter displayWaiter;
                displayWaiter.add(display, false);
                std::this_thread::sleep_for(std::chrono::milliseconds(300)); // clients say hello
                runFrames(display, displayWaiter, std::max(1, frames / 20), size); // warm-up
                double cpu0 = threadCpuMs(serverThread), all0 = processCpuMs();
                Result r = runFrames(display, displayWaiter, frames, size);
                double serverCpuMs = threadCpuMs(serverThread) - cpu0;
                double allCpuMs = processCpuMs() - all0;
                stopClients = true;
                for (auto& w : workers)
                    w.join();
                stop = true;
                serverThread.join();
                // Over the warm-up and the measured frames (the counters are read once the server
                // stopped).
                const ImageServerCounters& c = server.counters();
                double perFrame = 1.0 / double(c.framesCompleted);
                std::printf(
                    "%-28s %-4s %-4s %d clients x %d credits x <=%2s tiles, spot checks %.2f: "
                    "%7.0f tiles/s, %.3f "
                    "ms/frame wall (median %.3f, p95 %.3f), camera change -> first tile %.3f ms "
                    "(median); "
                    "server CPU %.3f ms/frame = %.0f tiles per server CPU second; all threads "
                    "CPU %.3f ms/frame\n",
                    label, transport.c_str(), encodingName.c_str(), clients, credits, tpc.c_str(),
                    spotCheck, r.tilesPerS, r.msPerFrame, r.medianMs, r.p95Ms, r.firstTileMedianMs,
                    serverCpuMs / frames, r.tiles / (serverCpuMs / 1000.0), allCpuMs / frames);
                std::printf(
                    "%-28s messages per frame: clients -> server %.1f, server -> clients %.1f, "
                    "server -> display %.1f\n",
                    "", c.clientMessagesIn * perFrame, c.clientMessagesOut * perFrame,
                    c.displayMessagesOut * perFrame);
                std::fflush(stdout);
            }
        }
        if (quick)
            break;
    }
    return 0;
}
