// Volume readers: every format written byte by byte here (both byte orders, gzip/zlib, anisotropic
// spacing, origins), read back and compared voxel by voxel; then the bad-input cases.
#include <doctest/doctest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>
#include <zlib.h>

#include "k10/preprocess/io/volume_reader.hpp"
#include "k10/util/input_error.hpp"
#include "test_data.hpp"

using namespace k10;

namespace {

std::string tmpPath(const std::string& name) {
    return "/tmp/k10_vol_" + std::to_string(getpid()) + "_" + name;
}

// Little byte writer: every multi-byte value in the chosen byte order.
struct Bytes {
    std::string data;
    template <typename T> void put(T v, bool big) {
        unsigned char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        if (big != (std::endian::native == std::endian::big))
            for (size_t i = 0; i < sizeof(T) / 2; ++i)
                std::swap(b[i], b[sizeof(T) - 1 - i]);
        data.append(reinterpret_cast<char*>(b), sizeof(T));
    }
    template <typename T> void putAt(size_t offset, T v, bool big) {
        Bytes tmp;
        tmp.put(v, big);
        data.replace(offset, sizeof(T), tmp.data);
    }
    void text(const std::string& s) { data += s; }
};

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

void writeGzip(const std::string& path, const std::string& bytes) {
    gzFile gz = gzopen(path.c_str(), "wb");
    REQUIRE(gz != nullptr);
    REQUIRE(gzwrite(gz, bytes.data(), unsigned(bytes.size())) == int(bytes.size()));
    gzclose(gz);
}

std::string gzipBytes(const std::string& bytes) {
    const std::string path = tmpPath("scratch.gz");
    writeGzip(path, bytes);
    std::ifstream in(path, std::ios::binary);
    std::string out((std::istreambuf_iterator<char>(in)), {});
    std::remove(path.c_str());
    return out;
}

std::string zlibBytes(const std::string& bytes) {
    uLongf size = compressBound(uLong(bytes.size()));
    std::string out(size, '\0');
    REQUIRE(compress2(reinterpret_cast<Bytef*>(out.data()), &size,
                      reinterpret_cast<const Bytef*>(bytes.data()), uLong(bytes.size()),
                      6) == Z_OK);
    out.resize(size);
    return out;
}

// The test grid: non-cubic so that a swapped axis shows.
constexpr int NX = 5, NY = 4, NZ = 3;
int pattern(int i, int j, int k) {
    return (i + 3 * j + 7 * k) % 11;
} // 0..10

template <typename T> std::string samples(std::function<T(int)> f, bool big) {
    Bytes b;
    for (int k = 0; k < NZ; ++k)
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i)
                b.put<T>(f(pattern(i, j, k)), big);
    return b.data;
}

void checkGrid(const BinaryVolume& v, std::array<int64_t, 3> dims, std::array<double, 3> spacing,
               std::array<double, 3> origin) {
    CHECK(v.grid.dims == dims);
    for (int a = 0; a < 3; ++a) {
        CHECK(v.grid.spacing[a] == doctest::Approx(spacing[a]).epsilon(1e-6));
        CHECK(v.grid.origin[a] == doctest::Approx(origin[a]).epsilon(1e-6));
    }
    CHECK(v.inside.size() == v.grid.voxelCount());
}

// Every voxel equals the predicate on the pattern value.
void checkVoxels(const BinaryVolume& v, const std::function<bool(int)>& in) {
    REQUIRE(v.grid.dims == std::array<int64_t, 3>{NX, NY, NZ});
    size_t wrong = 0, inside = 0;
    for (int k = 0; k < NZ; ++k)
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i) {
                wrong += (v.at(i, j, k) != 0) != in(pattern(i, j, k));
                inside += v.at(i, j, k) != 0;
                CHECK(v.at(i, j, k) <= 1);
            }
    CHECK(wrong == 0);
    CHECK(inside > 0);
    CHECK(inside < v.inside.size());
}

VolumeSelection label(double v) {
    return {v, std::nullopt};
}
VolumeSelection threshold(double t) {
    return {std::nullopt, t};
}

std::string nrrdHeader(const std::string& type, const std::string& extra) {
    return "NRRD0004\n# written by the K10 test\ntype: " + type + "\ndimension: 3\nsizes: 5 4 3\n" +
           extra;
}

// A NIfTI-1 single-file header (348 bytes + 4-byte extension flag), fields at their offsets.
std::string niftiHeader(int16_t datatype, int16_t bitpix, std::array<float, 3> pixdim,
                        std::array<float, 3> offset, float slope, float inter, bool big,
                        std::array<int16_t, 3> dims = {NX, NY, NZ}) {
    Bytes h;
    h.data.assign(352, '\0');
    h.putAt<int32_t>(0, 348, big);
    h.putAt<int16_t>(40, 3, big);
    for (int a = 0; a < 3; ++a)
        h.putAt<int16_t>(42 + 2 * a, dims[size_t(a)], big);
    for (int a = 3; a < 7; ++a)
        h.putAt<int16_t>(42 + 2 * a, 1, big);
    h.putAt<int16_t>(70, datatype, big);
    h.putAt<int16_t>(72, bitpix, big);
    h.putAt<float>(76, 1.0f, big); // qfac
    for (int a = 0; a < 3; ++a)
        h.putAt<float>(80 + 4 * a, pixdim[size_t(a)], big);
    h.putAt<float>(108, 352.0f, big); // vox_offset
    h.putAt<float>(112, slope, big);
    h.putAt<float>(116, inter, big);
    h.putAt<int16_t>(252, 1, big); // qform_code: scanner
    for (int a = 0; a < 3; ++a)
        h.putAt<float>(268 + 4 * a, offset[size_t(a)], big);
    h.data.replace(344, 4, std::string("n+1\0", 4));
    return h.data;
}

std::string inrHeader(const std::string& fields) {
    std::string h = "#INRIMAGE-4#{\n" + fields;
    const std::string end = "##}\n";
    size_t total = (h.size() + end.size() + 255) / 256 * 256;
    h.append(total - h.size() - end.size(), '\n');
    return h + end;
}

std::string inrFields(const std::string& type, int bits, const std::string& cpu) {
    return "XDIM=5\nYDIM=4\nZDIM=3\nVDIM=1\nTYPE=" + type + "\nPIXSIZE=" + std::to_string(bits) +
           " bits\nSCALE=2**0\nCPU=" + cpu + "\nVX=0.5\nVY=0.75\nVZ=2\n";
}

// The message is one line "<path>: <problem>" and mentions what.
void expectError(const std::string& path, const VolumeSelection& sel, const std::string& what,
                 const RawVolumeSpec& raw = {}) {
    CAPTURE(path);
    CAPTURE(what);
    try {
        readVolume(path, sel, raw);
        FAIL("no InputError for " << path);
    } catch (const InputError& e) {
        const std::string msg = e.what();
        CAPTURE(msg);
        CHECK(msg.rfind(path + ": ", 0) == 0);
        CHECK(msg.find('\n') == std::string::npos);
        CHECK(msg.find(what) != std::string::npos);
    }
}

} // namespace

TEST_CASE("isVolumePath recognises the volume extensions") {
    for (const char* p : {"a.nrrd", "a.nhdr", "a.nii", "a.nii.gz", "a.inr", "a.inr.gz", "a.mha",
                          "a.mhd", "a.raw", "dir/A.NII.GZ"})
        CHECK(isVolumePath(p));
    for (const char* p : {"a.off", "a.gz", "a.ply", "nrrd", "a.nii.bz2", "a.hdr"})
        CHECK_FALSE(isVolumePath(p));
}

TEST_CASE("NRRD attached raw uint8 with spacings and origin, label selection") {
    const std::string path = tmpPath("u8.nrrd");
    writeFile(path, nrrdHeader("uchar", "encoding: raw\nspacings: 0.5 0.75 2\n"
                                        "space origin: (1.5,-2,10)\n\n") +
                        samples<uint8_t>([](int v) { return uint8_t(v); }, false));
    BinaryVolume v = readVolume(path, label(3));
    checkGrid(v, {NX, NY, NZ}, {0.5, 0.75, 2}, {1.5, -2, 10});
    checkVoxels(v, [](int x) { return x == 3; });
    checkVoxels(readVolume(path, {}), [](int x) { return x != 0; });
    std::remove(path.c_str());
}

TEST_CASE("NRRD gzip big-endian int16 with space directions, threshold selection") {
    const std::string path = tmpPath("i16.nrrd");
    writeFile(path,
              nrrdHeader("short", "endian: big\nencoding: gzip\nspace: RAS\n"
                                  "space directions: (0.3,0,0) (0,0.4,0) (0,0,1.7)\n"
                                  "space origin: (0,1,2)\n\n") +
                  gzipBytes(samples<int16_t>([](int v) { return int16_t(v * 300 - 1500); }, true)));
    BinaryVolume v = readVolume(path, threshold(300));
    checkGrid(v, {NX, NY, NZ}, {0.3, 0.4, 1.7}, {0, 1, 2});
    checkVoxels(v, [](int x) { return x * 300 - 1500 >= 300; });
    std::remove(path.c_str());
}

TEST_CASE("NRRD detached header with float, double and uint16 data files") {
    const std::string hdr = tmpPath("f32.nhdr"), data = tmpPath("f32.raw");
    writeFile(hdr, nrrdHeader("float", "endian: little\nencoding: raw\nspacings: 1 2 3\n"
                                       "data file: " +
                                           std::filesystem::path(data).filename().string() + "\n"));
    writeFile(data, samples<float>([](int v) { return float(v) * 0.25f - 0.5f; }, false));
    BinaryVolume v = readVolume(hdr, threshold(1.0));
    checkGrid(v, {NX, NY, NZ}, {1, 2, 3}, {0, 0, 0});
    checkVoxels(v, [](int x) { return x * 0.25 - 0.5 >= 1.0; });
    // A decimal label on float32 samples matches the float nearest to it.
    writeFile(data, samples<float>([](int v) { return float(v) * 0.1f; }, false));
    checkVoxels(readVolume(hdr, label(0.7)), [](int x) { return x == 7; });

    // Big-endian double, data after a 7-byte preamble located by "byte skip: -1".
    writeFile(hdr, nrrdHeader("double", "endian: big\nencoding: raw\nbyte skip: -1\n"
                                        "data file: " +
                                            data + "\n"));
    writeFile(data, "garbage" + samples<double>([](int v) { return v / 8.0; }, true));
    checkVoxels(readVolume(hdr, label(5 / 8.0)), [](int x) { return x == 5; });

    // Detached gzip uint16 big-endian.
    writeFile(hdr, nrrdHeader("uint16", "endian: big\nencoding: gz\ndata file: " + data + "\n"));
    writeGzip(data, samples<uint16_t>([](int v) { return uint16_t(v * 1000); }, true));
    checkVoxels(readVolume(hdr, label(7000)), [](int x) { return x == 7; });
    std::remove(hdr.c_str());
    std::remove(data.c_str());
}

TEST_CASE("NIfTI-1 .nii and .nii.gz, both byte orders, pixdim, qoffset, scl_slope") {
    const std::string nii = tmpPath("f.nii"), niigz = tmpPath("u.nii.gz");
    // float32 little-endian, no scaling.
    writeFile(nii, niftiHeader(16, 32, {0.9f, 1.1f, 2.5f}, {-10, 20, 30}, 0, 0, false) +
                       samples<float>([](int v) { return float(v) - 4.5f; }, false));
    BinaryVolume v = readVolume(nii, threshold(0.0));
    checkGrid(v, {NX, NY, NZ}, {0.9, 1.1, 2.5}, {-10, 20, 30});
    checkVoxels(v, [](int x) { return x - 4.5 >= 0; });

    // int16 big-endian with value = raw * 2 + 1: the selection sees the scaled value.
    writeFile(nii, niftiHeader(4, 16, {1, 1, 3}, {0, 0, 0}, 2.0f, 1.0f, true) +
                       samples<int16_t>([](int v) { return int16_t(v); }, true));
    v = readVolume(nii, label(2 * 6 + 1));
    checkGrid(v, {NX, NY, NZ}, {1, 1, 3}, {0, 0, 0});
    checkVoxels(v, [](int x) { return x == 6; });

    // Compressed uint16 big-endian.
    writeGzip(niigz, niftiHeader(512, 16, {0.5f, 0.5f, 1.5f}, {1, 2, 3}, 1, 0, true) +
                         samples<uint16_t>([](int v) { return uint16_t(v * 100); }, true));
    v = readVolume(niigz, label(400));
    checkGrid(v, {NX, NY, NZ}, {0.5, 0.5, 1.5}, {1, 2, 3});
    checkVoxels(v, [](int x) { return x == 4; });
    std::remove(nii.c_str());
    std::remove(niigz.c_str());
}

TEST_CASE("INRIMAGE-4 .inr and .inr.gz in both byte orders") {
    const std::string inr = tmpPath("a.inr"), inrgz = tmpPath("b.inr.gz");
    writeFile(inr, inrHeader(inrFields("unsigned fixed", 8, "decm")) +
                       samples<uint8_t>([](int v) { return uint8_t(v * 20); }, false));
    BinaryVolume v = readVolume(inr, label(100));
    checkGrid(v, {NX, NY, NZ}, {0.5, 0.75, 2}, {0, 0, 0});
    checkVoxels(v, [](int x) { return x == 5; });

    writeGzip(inrgz, inrHeader(inrFields("signed fixed", 16, "sun")) +
                         samples<int16_t>([](int v) { return int16_t(-v * 1000); }, true));
    v = readVolume(inrgz, threshold(-3000));
    checkGrid(v, {NX, NY, NZ}, {0.5, 0.75, 2}, {0, 0, 0});
    checkVoxels(v, [](int x) { return -x * 1000 >= -3000; });

    writeFile(inr, inrHeader(inrFields("float", 32, "sgi")) +
                       samples<float>([](int v) { return float(v) / 3.0f; }, true));
    checkVoxels(readVolume(inr, threshold(2.9 / 3.0)),
                [](int x) { return float(x) / 3.0f >= float(2.9 / 3.0); });

    writeFile(inr, inrHeader(inrFields("float", 64, "pc")) +
                       samples<double>([](int v) { return v * 1e-3; }, false));
    checkVoxels(readVolume(inr, {}), [](int x) { return x != 0; });
    std::remove(inr.c_str());
    std::remove(inrgz.c_str());
}

TEST_CASE("MetaImage .mha attached, compressed, and .mhd with a data file") {
    const std::string mha = tmpPath("a.mha"), mhd = tmpPath("b.mhd"), raw = tmpPath("b.img");
    const std::string common = "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\n"
                               "ElementSpacing = 0.8 0.8 1.6\nOffset = 5 -5 12.5\n";
    writeFile(mha, common +
                       "BinaryData = True\nBinaryDataByteOrderMSB = True\n"
                       "ElementType = MET_USHORT\nElementDataFile = LOCAL\n" +
                       samples<uint16_t>([](int v) { return uint16_t(v + 60000); }, true));
    BinaryVolume v = readVolume(mha, label(60008));
    checkGrid(v, {NX, NY, NZ}, {0.8, 0.8, 1.6}, {5, -5, 12.5});
    checkVoxels(v, [](int x) { return x == 8; });

    const std::string packed =
        zlibBytes(samples<int16_t>([](int v) { return int16_t(v - 5); }, false));
    writeFile(mha, common +
                       "ElementType = MET_SHORT\nCompressedData = True\nCompressedDataSize = " +
                       std::to_string(packed.size()) + "\nElementDataFile = LOCAL\n" + packed);
    checkVoxels(readVolume(mha, threshold(2)), [](int x) { return x - 5 >= 2; });

    writeFile(mhd, common +
                       "ElementType = MET_FLOAT\nElementByteOrderMSB = False\n"
                       "ElementDataFile = " +
                       std::filesystem::path(raw).filename().string() + "\n");
    writeFile(raw, samples<float>([](int v) { return float(v) * 1.5f; }, false));
    v = readVolume(mhd, label(4.5));
    checkGrid(v, {NX, NY, NZ}, {0.8, 0.8, 1.6}, {5, -5, 12.5});
    checkVoxels(v, [](int x) { return x == 3; });
    std::remove(mha.c_str());
    std::remove(mhd.c_str());
    std::remove(raw.c_str());
}

TEST_CASE("headerless raw with the layout given on the command line") {
    const std::string path = tmpPath("a.raw");
    writeFile(path, samples<uint8_t>([](int v) { return uint8_t(v); }, false));
    RawVolumeSpec spec;
    spec.dims = std::array<int64_t, 3>{NX, NY, NZ};
    spec.type = "uint8";
    BinaryVolume v = readVolume(path, label(10), spec);
    checkGrid(v, {NX, NY, NZ}, {1, 1, 1}, {0, 0, 0});
    checkVoxels(v, [](int x) { return x == 10; });

    writeFile(path, samples<float>([](int v) { return float(v) - 0.5f; }, true));
    spec.type = "float32";
    spec.bigEndian = true;
    spec.spacing = std::array<double, 3>{0.25, 0.5, 4};
    v = readVolume(path, threshold(4.5), spec);
    checkGrid(v, {NX, NY, NZ}, {0.25, 0.5, 4}, {0, 0, 0});
    checkVoxels(v, [](int x) { return x - 0.5 >= 4.5; });

    writeFile(path, samples<uint16_t>([](int v) { return uint16_t(v * 4000); }, false));
    spec = {};
    spec.dims = std::array<int64_t, 3>{NX, NY, NZ};
    spec.type = "uint16";
    checkVoxels(readVolume(path, threshold(32000), spec), [](int x) { return x >= 8; });
    std::remove(path.c_str());
}

TEST_CASE("bad input: extension, missing file, raw without layout, both selections") {
    const std::string other = tmpPath("a.xyz");
    writeFile(other, "whatever");
    expectError(other, {}, "unknown volume format");
    std::remove(other.c_str());
    expectError(tmpPath("missing.nrrd"), {}, "no such file");
    const std::string raw = tmpPath("bare.raw");
    writeFile(raw, std::string(60, '\1'));
    expectError(raw, {}, "needs --dims X,Y,Z and --type");
    RawVolumeSpec spec;
    spec.dims = std::array<int64_t, 3>{NX, NY, NZ};
    spec.type = "complex64";
    expectError(raw, {}, "unsupported voxel type", spec);
    expectError(raw, {1.0, 2.0}, "not both");
    std::remove(raw.c_str());
}

TEST_CASE("bad input: truncated data in every format") {
    const std::string body8 = samples<uint8_t>([](int v) { return uint8_t(v); }, false);
    const std::string cut8 = body8.substr(0, body8.size() - 7);

    const std::string nrrd = tmpPath("t.nrrd");
    writeFile(nrrd, nrrdHeader("uint8", "encoding: raw\n\n") + cut8);
    expectError(nrrd, {}, "truncated data");
    // A gzip stream cut in the middle.
    const std::string gz = gzipBytes(samples<float>([](int v) { return float(v); }, false));
    writeFile(nrrd, nrrdHeader("float", "endian: little\nencoding: gzip\n\n") +
                        gz.substr(0, gz.size() / 2));
    expectError(nrrd, {}, "truncated");
    // Garbage in the middle of the deflate stream: zlib's own check catches it.
    std::string bad = gz;
    for (size_t i = 12; i < bad.size() - 8; ++i)
        bad[i] = char(0xff - i);
    writeFile(nrrd, nrrdHeader("float", "endian: little\nencoding: gzip\n\n") + bad);
    expectError(nrrd, {}, "corrupt gzip data");
    std::remove(nrrd.c_str());

    // Detached data: the message still starts with the header's path.
    const std::string nhdr = tmpPath("t.nhdr"), data = tmpPath("t_data.raw");
    writeFile(nhdr, nrrdHeader("uint8", "encoding: raw\ndata file: " + data + "\n"));
    expectError(nhdr, {}, "no such file");
    writeFile(data, cut8);
    expectError(nhdr, {}, "truncated data");
    writeFile(nhdr, nrrdHeader("uint8", "encoding: gzip\ndata file: " + data + "\n"));
    writeFile(data, gzipBytes(body8).substr(0, 20));
    expectError(nhdr, {}, "truncated");
    std::remove(nhdr.c_str());
    std::remove(data.c_str());

    const std::string nii = tmpPath("t.nii");
    writeFile(nii, niftiHeader(2, 8, {1, 1, 1}, {0, 0, 0}, 0, 0, false) + cut8);
    expectError(nii, {}, "truncated data");
    std::remove(nii.c_str());

    const std::string inr = tmpPath("t.inr.gz");
    writeGzip(inr, inrHeader(inrFields("unsigned fixed", 8, "decm")) + cut8);
    expectError(inr, {}, "truncated data");
    writeFile(inr, inrHeader(inrFields("unsigned fixed", 8, "decm")).substr(0, 100));
    expectError(inr, {}, "header");
    std::remove(inr.c_str());

    const std::string mha = tmpPath("t.mha");
    const std::string packed = zlibBytes(body8);
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR\nCompressedData = True\n"
                   "ElementDataFile = LOCAL\n" +
                       packed.substr(0, packed.size() - 10));
    expectError(mha, {}, "truncated");
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR\n"
                   "ElementDataFile = LOCAL\n" +
                       cut8);
    expectError(mha, {}, "truncated data");
    std::remove(mha.c_str());

    const std::string raw = tmpPath("t.raw");
    writeFile(raw, cut8);
    RawVolumeSpec spec;
    spec.dims = std::array<int64_t, 3>{NX, NY, NZ};
    spec.type = "uint8";
    expectError(raw, {}, "truncated data", spec);
    std::remove(raw.c_str());
}

TEST_CASE("bad input: more data than the header describes") {
    const std::string body8 = samples<uint8_t>([](int v) { return uint8_t(v); }, false) + "extra";
    const std::string nrrd = tmpPath("m.nrrd");
    writeFile(nrrd, nrrdHeader("uint8", "encoding: raw\n\n") + body8);
    expectError(nrrd, {}, "header/data size mismatch");
    writeFile(nrrd, nrrdHeader("uint8", "encoding: gzip\n\n") + gzipBytes(body8));
    expectError(nrrd, {}, "header/data size mismatch");
    std::remove(nrrd.c_str());
    const std::string inr = tmpPath("m.inr");
    writeFile(inr, inrHeader(inrFields("unsigned fixed", 8, "decm")) + body8);
    expectError(inr, {}, "header/data size mismatch");
    std::remove(inr.c_str());
    const std::string nii = tmpPath("m.nii.gz");
    writeGzip(nii, niftiHeader(2, 8, {1, 1, 1}, {0, 0, 0}, 0, 0, false) + body8);
    expectError(nii, {}, "header/data size mismatch");
    std::remove(nii.c_str());
    const std::string mha = tmpPath("m.mha");
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR\nCompressedData = True\n"
                   "ElementDataFile = LOCAL\n" +
                       zlibBytes(body8));
    expectError(mha, {}, "header/data size mismatch");
    std::remove(mha.c_str());
    const std::string raw = tmpPath("m.raw");
    writeFile(raw, body8);
    RawVolumeSpec spec;
    spec.dims = std::array<int64_t, 3>{NX, NY, NZ};
    spec.type = "uint8";
    expectError(raw, {}, "header/data size mismatch", spec);
    std::remove(raw.c_str());
}

TEST_CASE("bad input: unsupported types and multi-component voxels") {
    const std::string body = std::string(NX * NY * NZ * 8, '\0');
    const std::string nrrd = tmpPath("u.nrrd");
    writeFile(nrrd, nrrdHeader("complex", "encoding: raw\n\n") + body);
    expectError(nrrd, {}, "unsupported voxel type");
    writeFile(nrrd, nrrdHeader("uint8", "encoding: bzip2\n\n") + body);
    expectError(nrrd, {}, "unsupported encoding");
    writeFile(nrrd,
              "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 3 5 4 3\nencoding: raw\n\n" + body);
    expectError(nrrd, {}, "multi-component");
    std::remove(nrrd.c_str());
    const std::string nii = tmpPath("u.nii");
    writeFile(nii, niftiHeader(32, 64, {1, 1, 1}, {0, 0, 0}, 0, 0, false) + body); // complex64
    expectError(nii, {}, "unsupported voxel type");
    std::remove(nii.c_str());
    const std::string inr = tmpPath("u.inr");
    writeFile(inr, inrHeader(inrFields("packed", 8, "decm")) + body);
    expectError(inr, {}, "unsupported voxel type");
    writeFile(inr, inrHeader(inrFields("float", 16, "decm")) + body);
    expectError(inr, {}, "unsupported voxel type");
    writeFile(inr, inrHeader("XDIM=5\nYDIM=4\nZDIM=3\nVDIM=3\nTYPE=unsigned fixed\n"
                             "PIXSIZE=8 bits\nCPU=decm\n") +
                       body.substr(0, NX * NY * NZ * 3));
    expectError(inr, {}, "multi-component");
    std::remove(inr.c_str());
    const std::string mha = tmpPath("u.mha");
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_STRING\nElementDataFile = "
                   "LOCAL\n" +
                       body);
    expectError(mha, {}, "unsupported voxel type");
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR_ARRAY\n"
                   "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n" +
                       body);
    expectError(mha, {}, "multi-component");
    std::remove(mha.c_str());
}

TEST_CASE("bad input: malformed headers") {
    const std::string body8 = samples<uint8_t>([](int v) { return uint8_t(v); }, false);
    const std::string nrrd = tmpPath("h.nrrd");
    writeFile(nrrd, "not a nrrd at all\n\n" + body8);
    expectError(nrrd, {}, "malformed header");
    writeFile(nrrd, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 x 3\nencoding: raw\n\n" + body8);
    expectError(nrrd, {}, "malformed header");
    writeFile(nrrd, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 4 3\nencoding raw\n\n" + body8);
    expectError(nrrd, {}, "malformed header");
    writeFile(nrrd, "NRRD0004\ntype: uint8\nsizes: 5 4 3\nencoding: raw\n\n" + body8);
    expectError(nrrd, {}, "missing 'dimension'");
    std::remove(nrrd.c_str());
    const std::string nii = tmpPath("h.nii");
    writeFile(nii, std::string(348, 'x') + body8);
    expectError(nii, {}, "malformed header");
    std::remove(nii.c_str());
    const std::string inr = tmpPath("h.inr");
    writeFile(inr, inrHeader("YDIM=4\nZDIM=3\nTYPE=unsigned fixed\nPIXSIZE=8 bits\n") + body8);
    expectError(inr, {}, "missing XDIM");
    writeFile(inr, inrHeader(inrFields("unsigned fixed", 8, "vax")) + body8);
    expectError(inr, {}, "unknown CPU");
    writeFile(inr, "#INRIMAGE-4#{\nXDIM=5\n" + std::string(300, '\n'));
    expectError(inr, {}, "malformed header");
    std::remove(inr.c_str());
    const std::string mha = tmpPath("h.mha");
    writeFile(mha, "NDims = 3\nDimSize 5 4 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
                       body8);
    expectError(mha, {}, "malformed header");
    writeFile(mha, "NDims = 3\nDimSize = 5 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
                       body8);
    expectError(mha, {}, "malformed header");
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR\n");
    expectError(mha, {}, "no ElementDataFile");
    std::remove(mha.c_str());
}

TEST_CASE("bad input: zero, negative and absurd dimensions") {
    const std::string nrrd = tmpPath("d.nrrd");
    writeFile(nrrd, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 5 0 3\nencoding: raw\n\n");
    expectError(nrrd, {}, "zero or negative dimension");
    // 2^36 voxels: refused from the header alone, before any allocation.
    writeFile(nrrd,
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4096 4096 4096\nencoding: raw\n\n");
    expectError(nrrd, {}, "absurd dimensions");
    writeFile(nrrd, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 9223372036854775807 "
                    "9223372036854775807 2\nencoding: gzip\n\n");
    expectError(nrrd, {}, "absurd dimensions");
    std::remove(nrrd.c_str());
    const std::string inr = tmpPath("d.inr");
    writeFile(inr, inrHeader("XDIM=-5\nYDIM=4\nZDIM=3\nTYPE=unsigned fixed\nPIXSIZE=8 bits\n"));
    expectError(inr, {}, "zero or negative dimension");
    writeFile(inr,
              inrHeader("XDIM=100000\nYDIM=100000\nZDIM=100000\nTYPE=float\nPIXSIZE=32 bits\n"));
    expectError(inr, {}, "absurd dimensions");
    std::remove(inr.c_str());
    const std::string mha = tmpPath("d.mha");
    writeFile(mha,
              "NDims = 3\nDimSize = 5 4 -3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n");
    expectError(mha, {}, "zero or negative dimension");
    std::remove(mha.c_str());
    const std::string nii = tmpPath("d.nii.gz");
    writeGzip(nii, niftiHeader(2, 8, {1, 1, 1}, {0, 0, 0}, 0, 0, false, {32000, 32000, 32000}));
    expectError(nii, {}, "absurd dimensions");
    std::remove(nii.c_str());
    const std::string raw = tmpPath("d.raw");
    writeFile(raw, "x");
    RawVolumeSpec spec;
    spec.type = "uint8";
    spec.dims = std::array<int64_t, 3>{0, 1, 1};
    expectError(raw, {}, "zero or negative dimension", spec);
    spec.dims = std::array<int64_t, 3>{1 << 20, 1 << 20, 1 << 20};
    expectError(raw, {}, "absurd dimensions", spec);
    std::remove(raw.c_str());
}

TEST_CASE("bad input: NaN, zero and negative spacing") {
    const std::string body8 = samples<uint8_t>([](int v) { return uint8_t(v); }, false);
    const std::string nrrd = tmpPath("s.nrrd");
    writeFile(nrrd, nrrdHeader("uint8", "encoding: raw\nspacings: 1 nan 1\n\n") + body8);
    expectError(nrrd, {}, "invalid spacing");
    writeFile(nrrd, nrrdHeader("uint8", "encoding: raw\nspace directions: (1,0,0) (0,0,0) "
                                        "(0,0,1)\n\n") +
                        body8);
    expectError(nrrd, {}, "invalid spacing");
    std::remove(nrrd.c_str());
    const std::string inr = tmpPath("s.inr");
    writeFile(inr, inrHeader("XDIM=5\nYDIM=4\nZDIM=3\nTYPE=unsigned fixed\nPIXSIZE=8 bits\n"
                             "VX=-1\n") +
                       body8);
    expectError(inr, {}, "invalid spacing");
    std::remove(inr.c_str());
    const std::string mha = tmpPath("s.mha");
    writeFile(mha, "NDims = 3\nDimSize = 5 4 3\nElementSpacing = 1 0 1\nElementType = MET_UCHAR\n"
                   "ElementDataFile = LOCAL\n" +
                       body8);
    expectError(mha, {}, "invalid spacing");
    std::remove(mha.c_str());
    const std::string nii = tmpPath("s.nii");
    writeFile(nii, niftiHeader(2, 8, {1, 0, 1}, {0, 0, 0}, 0, 0, false) + body8);
    expectError(nii, {}, "invalid spacing");
    std::remove(nii.c_str());
    const std::string raw = tmpPath("s.raw");
    writeFile(raw, body8);
    RawVolumeSpec spec;
    spec.type = "uint8";
    spec.dims = std::array<int64_t, 3>{NX, NY, NZ};
    spec.spacing = std::array<double, 3>{1, 1, -2};
    expectError(raw, {}, "invalid spacing", spec);
    std::remove(raw.c_str());
}

TEST_CASE("real volumes from K10_DATA (skipped when absent)") {
    const std::string dir = test::dataDir();
    const std::string liver = dir + "/volumes/liver.inr.gz";
    const std::string skull = dir + "/volumes/skull_2.9.inr";
    if (!std::filesystem::exists(liver) || !std::filesystem::exists(skull)) {
        test::reportSkip("K10_DATA volumes not found in " + dir);
        return;
    }
    auto t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    BinaryVolume v = readVolume(liver, label(255));
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    double cpuMs = 1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC;
    MESSAGE("liver.inr.gz read in " << ms << " ms wall, " << cpuMs << " ms CPU");
    checkGrid(v, {438, 353, 165}, {0.617188, 0.617188, 1.33333}, {0, 0, 0});
    const size_t in = v.countInside();
    CHECK(in > 0);
    CHECK(in < v.inside.size());
    BinaryVolume none = readVolume(liver, label(254));
    CHECK(none.countInside() < in);

    BinaryVolume s = readVolume(skull, threshold(2.9));
    checkGrid(s, {64, 64, 64}, {3.94305, 3.94305, 3.65079}, {0, 0, 0});
    CHECK(s.countInside() > 0);
    CHECK(s.countInside() < s.inside.size());
    // A lower threshold can only add voxels.
    CHECK(readVolume(skull, threshold(1.0)).countInside() >= s.countInside());
}

TEST_CASE("bad input: every prefix of a valid file is refused, corrupt bytes never crash") {
    const std::string body = samples<int16_t>([](int v) { return int16_t(v * 7 - 20); }, false);
    const std::vector<std::pair<std::string, std::string>> files = {
        {"p.nrrd",
         nrrdHeader("short", "endian: little\nencoding: raw\nspacings: 1 1 2\n\n") + body},
        {"p.inr", inrHeader(inrFields("signed fixed", 16, "decm")) + body},
        {"p.mha",
         "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" + body},
        {"p.nii", niftiHeader(4, 16, {1, 1, 1}, {0, 0, 0}, 0, 0, false) + body},
        {"pz.nrrd", nrrdHeader("short", "endian: little\nencoding: gzip\n\n") + gzipBytes(body)},
        {"pz.inr.gz", gzipBytes(inrHeader(inrFields("signed fixed", 16, "decm")) + body)},
        {"pz.nii.gz", gzipBytes(niftiHeader(4, 16, {1, 1, 1}, {0, 0, 0}, 0, 0, false) + body)},
    };
    uint32_t rng = 12345;
    for (const auto& [name, bytes] : files) {
        const std::string path = tmpPath(name);
        const std::string fileName = name; // CAPTURE is a lambda: clang 14 takes no binding
        CAPTURE(fileName);
        writeFile(path, bytes);
        CHECK_NOTHROW(readVolume(path, {}));
        size_t refused = 0;
        for (size_t n = 0; n < bytes.size(); ++n) {
            writeFile(path, bytes.substr(0, n));
            try {
                readVolume(path, {});
            } catch (const InputError&) {
                ++refused;
            }
        }
        CHECK(refused == bytes.size());
        for (int trial = 0; trial < 80; ++trial) {
            std::string bad = bytes;
            for (int f = 0; f < 3; ++f) {
                rng = rng * 1664525u + 1013904223u;
                bad[(rng >> 8) % bad.size()] = char(rng >> 24);
            }
            writeFile(path, bad);
            try {
                BinaryVolume v = readVolume(path, {});
                CHECK(v.inside.size() == v.grid.voxelCount());
            } catch (const InputError&) {
            }
        }
        std::remove(path.c_str());
    }
}
