// The command-line contract every executable keeps through runMain, and K10_CHECK's exit.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "k10/cli/run_main.hpp"
#include "k10/util/check.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {

int runWith(std::vector<std::string> args, const std::function<int()>& body) {
    CLI::App app{"test"};
    LogFlags log;
    int value = 0;
    app.add_option("--value", value, "a number");
    addLogFlags(app, log);
    std::vector<char*> argv;
    args.insert(args.begin(), "k10-test");
    for (auto& a : args)
        argv.push_back(a.data());
    return runMain("k10-test", app, int(argv.size()), argv.data(), log, body);
}

// What `f` writes on stderr (fd 2 pointed at a temporary file meanwhile): no fork, since the
// test runner has worker threads and a forked copy could deadlock on their locks.
std::string stderrOf(const std::function<void()>& f) {
    std::fflush(stderr);
    char path[] = "/tmp/k10-run-main-XXXXXX";
    const int fd = ::mkstemp(path);
    REQUIRE(fd >= 0);
    const int saved = ::dup(2);
    ::dup2(fd, 2);
    f();
    std::fflush(stderr);
    ::dup2(saved, 2);
    ::close(saved);
    std::string err;
    char buf[256];
    ::lseek(fd, 0, SEEK_SET);
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
        err.append(buf, size_t(n));
    ::close(fd);
    ::unlink(path);
    return err;
}

// Runs this test binary again on the test case `name` with K10_TEST_CHILD=1 (posix_spawn: an
// exec, safe from a threaded process); returns its exit code and stderr.
std::pair<int, std::string> runChildCase(const char* name) {
    char path[] = "/tmp/k10-run-main-child-XXXXXX";
    const int fd = ::mkstemp(path);
    REQUIRE(fd >= 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fd, 2);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    std::string exe = "/proc/self/exe", filter = std::string("--test-case=") + name;
    char* argv[] = {exe.data(), filter.data(), nullptr};
    std::vector<std::string> envStore{"K10_TEST_CHILD=1"};
    std::vector<char*> envp;
    for (auto& e : envStore)
        envp.push_back(e.data());
    for (char** e = environ; *e; ++e)
        envp.push_back(*e);
    envp.push_back(nullptr);
    pid_t pid = 0;
    REQUIRE(posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, envp.data()) == 0);
    posix_spawn_file_actions_destroy(&actions);
    int status = 0;
    ::waitpid(pid, &status, 0);
    std::string err;
    char buf[256];
    ::lseek(fd, 0, SEEK_SET);
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
        err.append(buf, size_t(n));
    ::close(fd);
    ::unlink(path);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, err};
}

bool inChild() {
    return std::getenv("K10_TEST_CHILD") != nullptr;
}

} // namespace

TEST_CASE("runMain: exit codes 0, 1 and 2") {
    CHECK(runWith({"--quiet"}, [] { return 0; }) == 0);
    CHECK(runWith({"--quiet"}, [] { return 3; }) == 3);
    CHECK(runWith({"--no-such-flag"}, [] { return 0; }) == 2);
    CHECK(runWith({"--value", "x"}, [] { return 0; }) == 2);
    CHECK(runWith({"--quiet"}, []() -> int { throw InputError("in.nrrd", "truncated"); }) == 2);
    CHECK(runWith({"--quiet"}, []() -> int { throw std::runtime_error("bug"); }) == 1);
    CHECK(runWith({"--quiet"}, []() -> int { throw std::bad_alloc(); }) == 1);
}

TEST_CASE("runMain: --version and --help exit 0 without running the body") {
    bool ran = false;
    CHECK(runWith({"--version"}, [&] { return ran = true, 0; }) == 0);
    CHECK(runWith({"--help"}, [&] { return ran = true, 0; }) == 0);
    CHECK_FALSE(ran);
}

TEST_CASE("runMain: bad input is one line naming the program and the input") {
    int code = 0;
    const std::string err = stderrOf(
        [&] { code = runWith({"--quiet"}, []() -> int { throw InputError("in.nrrd", "bad"); }); });
    CHECK(code == 2);
    CHECK(err == "k10-test: in.nrrd: bad\n");
}

// Run by the next test case in a child process only.
TEST_CASE("K10_CHECK child: a failing check") {
    if (!inChild())
        return;
    const int depth = 200;
    K10_CHECK(depth < 128, "depth {}", depth);
}

TEST_CASE("K10_CHECK child: a passing check") {
    if (!inChild())
        return;
    K10_CHECK(1 + 1 == 2, "arithmetic");
}

TEST_CASE("K10_CHECK: a broken invariant exits 1 with one line naming it") {
    if (inChild())
        return;
    auto [code, err] = runChildCase("K10_CHECK child: a failing check");
    CHECK(code == 1);
    CHECK(err.find("check failed: depth < 128") != std::string::npos);
    CHECK(err.find("depth 200") != std::string::npos);
    CHECK(std::count(err.begin(), err.end(), '\n') == 1);
    auto [okCode, okErr] = runChildCase("K10_CHECK child: a passing check");
    CHECK(okCode == 0);
    CHECK(okErr.empty());
}
