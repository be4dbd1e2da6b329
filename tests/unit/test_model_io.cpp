#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <unistd.h>

#include "k10/model/model_hash.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {
Model sampleModel() {
    GridGeometry g;
    g.dims = {4, 5, 6};
    g.spacing = {1, 1, 2};
    BallSet b;
    b.push(1, 2, 3, 1.5f);
    b.push(2, 2, 3, 1.0f);
    return Model::singleLevel("synth:test", g, b);
}
std::string tmpPath(const char* name) {
    return "/tmp/k10_test_" + std::to_string(getpid()) + name;
}
} // namespace

TEST_CASE("model round-trips through the file with its hash") {
    Model m = sampleModel();
    const std::string path = tmpPath("_rt.k10");
    writeModel(m, path);
    Model r = readModel(path);
    CHECK(r.contentHash == m.contentHash);
    CHECK(r.balls.size() == 2);
    CHECK(r.grid.dims[2] == 6);
    CHECK(r.grid.spacing[2] == 2.0);
    CHECK(r.levelBalls(0).size() == 2);
    std::remove(path.c_str());
}

TEST_CASE("truncated and corrupted model files are rejected") {
    Model m = sampleModel();
    const std::string path = tmpPath("_bad.k10");
    writeModel(m, path);
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), std::streamsize(bytes.size() / 2 / 8 * 8));
    }
    CHECK_THROWS_AS(readModel(path), InputError);
    // Change the stored radius 1.5 into 1.75: the hash check must catch it.
    std::string flipped = bytes;
    const float original = 1.5f, changed = 1.75f;
    const std::string needle(reinterpret_cast<const char*>(&original), sizeof original);
    const size_t at = flipped.find(needle);
    REQUIRE(at != std::string::npos);
    flipped.replace(at, sizeof changed, reinterpret_cast<const char*>(&changed), sizeof changed);
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(flipped.data(), std::streamsize(flipped.size()));
    }
    CHECK_THROWS_AS(readModel(path), InputError);
    std::remove(path.c_str());
    CHECK_THROWS_AS(readModel(path), InputError);
}

TEST_CASE("model files with the older XXH3 hash are still read and get the BLAKE2b hash") {
    // Written by k10-preprocess before the hash became BLAKE2b (synth:sphere at 16, 520 bytes).
    const std::string path =
        std::string(K10_SOURCE_DIR) + "/tests/unit/data/legacy_xxh3_sphere.k10";
    Model m = readModel(path);
    CHECK(m.source == "synth:sphere");
    CHECK(m.contentHash.size() == 64);
    CHECK(m.contentHash == computeContentHash(m));
    // Written again, it carries the BLAKE2b hash, and reads back with the same one.
    const std::string again = tmpPath("_legacy_again.k10");
    Model copy = m;
    writeModel(copy, again);
    CHECK(readModel(again).contentHash == m.contentHash);
    std::remove(again.c_str());
    // A legacy file whose content no longer matches its XXH3 hash is still refused.
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    size_t at = bytes.find("6da9b02879ee6350");
    REQUIRE(at != std::string::npos);
    bytes[at] = '7';
    const std::string bad = tmpPath("_legacy_bad.k10");
    std::ofstream(bad, std::ios::binary) << bytes;
    CHECK_THROWS_AS(readModel(bad), InputError);
    std::remove(bad.c_str());
}

TEST_CASE("the content hash is a 64-digit BLAKE2b that changes with any ball") {
    Model a = sampleModel(), b = sampleModel();
    CHECK(computeContentHash(a).size() == 64);
    CHECK(computeContentHash(a) == computeContentHash(b));
    b.balls.radius[1] = std::nextafter(b.balls.radius[1], 10.0f);
    CHECK(computeContentHash(a) != computeContentHash(b));
}
