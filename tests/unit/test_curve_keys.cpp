#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

#include "k10/net/curve_keys.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {
std::filesystem::path freshDir(const char* name) {
    auto d = std::filesystem::temp_directory_path() /
             ("k10_keys_" + std::to_string(getpid()) + "_" + name);
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}
} // namespace

TEST_CASE("k10 key pairs round-trip and the secret file is private") {
    if (!curveAvailable())
        return; // nothing to test on a libzmq without CURVE
    auto dir = freshDir("rt");
    CurveKeyPair k = generateCurveKeyPair();
    CHECK(isZ85Key(k.publicKey));
    CHECK(isZ85Key(k.secretKey));
    CHECK(k.publicKey != k.secretKey);
    writeCurveKeyPair(k, (dir / "a").string());
    struct stat st {};
    REQUIRE(::stat((dir / "a.key").c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == 0600);
    CurveKeyPair r = readCurveKeyPair((dir / "a.key").string());
    CHECK(r.publicKey == k.publicKey);
    CHECK(r.secretKey == k.secretKey);
    CHECK(readCurvePublicKey((dir / "a.pub").string()) == k.publicKey);
    // Never over an existing pair.
    CHECK_THROWS_AS(writeCurveKeyPair(generateCurveKeyPair(), (dir / "a").string()), InputError);
    CHECK(readCurveKeyPair((dir / "a.key").string()).secretKey == k.secretKey);
    // A secret others can read is refused.
    ::chmod((dir / "a.key").c_str(), 0640);
    CHECK_THROWS_AS(readCurveKeyPair((dir / "a.key").string()), InputError);
    ::chmod((dir / "a.key").c_str(), 0604);
    CHECK_THROWS_AS(readCurveKeyPair((dir / "a.key").string()), InputError);
    std::filesystem::remove_all(dir);
}

TEST_CASE("a key file whose halves do not belong together is refused") {
    if (!curveAvailable())
        return;
    auto dir = freshDir("mix");
    CurveKeyPair a = generateCurveKeyPair(), b = generateCurveKeyPair();
    {
        std::ofstream out(dir / "mixed.key");
        out << "public " << a.publicKey << "\nsecret " << b.secretKey << "\n";
    }
    ::chmod((dir / "mixed.key").c_str(), 0600);
    CHECK_THROWS_AS(readCurveKeyPair((dir / "mixed.key").string()), InputError);
    {
        std::ofstream out(dir / "junk.key");
        out << "secret not-a-key\n";
    }
    ::chmod((dir / "junk.key").c_str(), 0600);
    CHECK_THROWS_AS(readCurveKeyPair((dir / "junk.key").string()), InputError);
    // The secret half's file is not a public key.
    CHECK_THROWS_AS(readCurvePublicKey((dir / "mixed.key").string()), InputError);
    std::filesystem::remove_all(dir);
}

TEST_CASE("allowlists come from a file of keys or a folder of .pub files") {
    if (!curveAvailable())
        return;
    auto dir = freshDir("list");
    std::filesystem::create_directories(dir / "clients");
    CurveKeyPair a = generateCurveKeyPair(), b = generateCurveKeyPair();
    writeCurveKeyPair(a, (dir / "clients" / "a").string());
    writeCurveKeyPair(b, (dir / "clients" / "b").string());
    auto keys = readCurveKeyList((dir / "clients").string());
    CHECK(keys.size() == 2); // the .key files in the folder are not read
    CHECK(keys.count(a.publicKey) == 1);
    CHECK(keys.count(b.publicKey) == 1);
    {
        std::ofstream out(dir / "list.txt");
        out << "# two keys\n" << a.publicKey << "\n\n" << b.publicKey << "\n";
    }
    CHECK(readCurveKeyList((dir / "list.txt").string()) == keys);
    {
        std::ofstream out(dir / "bad.txt");
        out << a.publicKey << "\nhello\n";
    }
    CHECK_THROWS_AS(readCurveKeyList((dir / "bad.txt").string()), InputError);
    std::filesystem::create_directories(dir / "empty");
    CHECK_THROWS_AS(readCurveKeyList((dir / "empty").string()), InputError);
    CHECK_THROWS_AS(readCurveKeyList((dir / "missing").string()), InputError);
    std::filesystem::remove_all(dir);
}
