#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <unistd.h>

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
