#include <doctest/doctest.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>

#include "k10/preprocess/io/mesh_reader.hpp"
#include "k10/util/input_error.hpp"

using namespace k10;

namespace {

std::string tmpFile(const std::string& name) {
    return "/tmp/k10_mesh_test_" + std::to_string(getpid()) + "_" + name;
}

std::string writeFile(const std::string& name, const std::string& bytes) {
    const std::string path = tmpFile(name);
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

double signedVolume(const TriangleMesh& m) {
    double v = 0;
    for (auto [a, b, c] : m.triangles)
        v += dot(m.vertices[a], cross(m.vertices[b], m.vertices[c])) / 6;
    return v;
}

// The unit cube [0,1]^3 as 8 vertices and 6 outward quads.
const double kCubeV[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                             {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
const int kCubeF[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                          {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

void checkCube(const TriangleMesh& m, size_t vertices = 8) {
    CHECK(m.vertices.size() == vertices);
    CHECK(m.triangles.size() == 12);
    CHECK(signedVolume(m) == doctest::Approx(1.0));
}

template <class T> void put(std::string& s, T v, bool big = false) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != (std::endian::native == std::endian::big))
        for (size_t i = 0; i < sizeof(T) / 2; ++i)
            std::swap(b[i], b[sizeof(T) - 1 - i]);
    s.append(b, sizeof(T));
}

std::string errorOf(const std::string& path) {
    try {
        readMesh(path);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

void checkError(const std::string& path, const std::string& phrase) {
    const std::string msg = errorOf(path);
    CAPTURE(msg);
    CHECK(msg.rfind(path + ": ", 0) == 0);
    CHECK(msg.find(phrase) != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
}

std::string offCube(const std::string& keyword, const std::string& vertexExtra,
                    const std::string& faceExtra) {
    std::string s = "# a comment line\n" + keyword + "\n8 6 0 # counts\n";
    for (auto& v : kCubeV)
        s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) +
             vertexExtra + "\n";
    for (auto& f : kCubeF)
        s += "4 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
             " " + std::to_string(f[3]) + faceExtra + "\n";
    return s;
}

std::string plyCube(const std::string& format, bool big, bool doubles, bool intCount) {
    std::string s = "ply\nformat " + format + " 1.0\ncomment made by a test\n";
    s += "element vertex 8\nproperty " + std::string(doubles ? "double" : "float") +
         " x\nproperty uchar red\nproperty " + (doubles ? "double" : "float") + " y\nproperty " +
         (doubles ? "double" : "float") + " z\nproperty float confidence\n";
    s += "element face 6\nproperty list " + std::string(intCount ? "int" : "uchar") + " " +
         (intCount ? "uint" : "int") + (intCount ? " vertex_index" : " vertex_indices") +
         "\nproperty list uchar float texcoord\nelement extra 2\nproperty short a\nend_header\n";
    const bool ascii = format == "ascii";
    for (auto& v : kCubeV) {
        if (ascii) {
            s += std::to_string(v[0]) + " 200 " + std::to_string(v[1]) + " " +
                 std::to_string(v[2]) + " 0.5\n";
            continue;
        }
        if (doubles)
            put(s, v[0], big);
        else
            put(s, float(v[0]), big);
        put(s, uint8_t(200), big);
        if (doubles) {
            put(s, v[1], big);
            put(s, v[2], big);
        } else {
            put(s, float(v[1]), big);
            put(s, float(v[2]), big);
        }
        put(s, 0.5f, big);
    }
    for (auto& f : kCubeF) {
        if (ascii) {
            s += "4 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
                 std::to_string(f[2]) + " " + std::to_string(f[3]) + " 2 0.1 0.2\n";
            continue;
        }
        if (intCount)
            put(s, int32_t(4), big);
        else
            put(s, uint8_t(4), big);
        for (int k = 0; k < 4; ++k) {
            if (intCount)
                put(s, uint32_t(f[k]), big);
            else
                put(s, int32_t(f[k]), big);
        }
        put(s, uint8_t(2), big);
        put(s, 0.1f, big);
        put(s, 0.2f, big);
    }
    for (int e = 0; e < 2; ++e) {
        if (ascii)
            s += "7\n";
        else
            put(s, int16_t(7), big);
    }
    return s;
}

std::string stlBinary(const std::string& header80, int dropBytes = 0) {
    std::string s = header80;
    s.resize(80, ' ');
    put(s, uint32_t(12));
    for (auto& f : kCubeF)
        for (int t = 0; t < 2; ++t) {
            const int idx[3] = {f[0], f[1 + t], f[2 + t]};
            for (int k = 0; k < 3; ++k)
                put(s, 0.0f);
            for (int c : idx)
                for (int k = 0; k < 3; ++k)
                    put(s, float(kCubeV[c][k]));
            put(s, uint16_t(0));
        }
    s.resize(s.size() - size_t(dropBytes));
    return s;
}

} // namespace

TEST_CASE("isMeshPath knows the mesh extensions in any case") {
    CHECK(isMeshPath("a/b/bunny.off"));
    CHECK(isMeshPath("X.PLY"));
    CHECK(isMeshPath("x.Obj"));
    CHECK(isMeshPath("x.stl"));
    CHECK_FALSE(isMeshPath("x.nrrd"));
    CHECK_FALSE(isMeshPath("off"));
    CHECK_FALSE(isMeshPath("dir.off/file"));
}

TEST_CASE("OFF and its C/N variants") {
    checkCube(readMesh(writeFile("a.off", offCube("OFF", "", ""))));
    checkCube(readMesh(writeFile("c.off", offCube("COFF", " 0.1 0.2 0.3 1.0", " 255 0 0"))));
    checkCube(readMesh(writeFile("n.off", offCube("NOFF", " 0 0 1", ""))));
    checkCube(readMesh(writeFile("cn.off", offCube("CNOFF", " 0 0 1 0.5 0.5 0.5", ""))));
    // Counts on the keyword line.
    std::string s = offCube("OFF", "", "");
    s.replace(s.find("OFF\n8 6 0"), 9, "OFF 8 6 0");
    checkCube(readMesh(writeFile("inline.off", s)));
}

TEST_CASE("PLY ascii, binary little and big endian, with extra properties and elements") {
    checkCube(readMesh(writeFile("a.ply", plyCube("ascii", false, false, false))));
    checkCube(readMesh(writeFile("le.ply", plyCube("binary_little_endian", false, true, false))));
    checkCube(readMesh(writeFile("be.ply", plyCube("binary_big_endian", true, false, true))));
    checkCube(readMesh(writeFile("be2.ply", plyCube("binary_big_endian", true, true, false))));
}

TEST_CASE("OBJ with texture/normal corners and negative indices") {
    std::string s = "# cube\nmtllib none.mtl\no cube\n";
    for (auto& v : kCubeV)
        s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) +
             "\n";
    s += "vt 0 0\nvn 0 0 1\ns off\n";
    int n = 0;
    for (auto& f : kCubeF) {
        s += "f";
        for (int k = 0; k < 4; ++k) {
            const int i = f[k] + 1;
            switch (n++ % 4) {
            case 0:
                s += " " + std::to_string(i);
                break;
            case 1:
                s += " " + std::to_string(i) + "/1";
                break;
            case 2:
                s += " " + std::to_string(i) + "//1";
                break;
            default:
                s += " " + std::to_string(i - 9) + "/1/1";
                break; // negative: i - 9 = -(8 - f)
            }
        }
        s += "\n";
    }
    checkCube(readMesh(writeFile("a.obj", s)));
}

TEST_CASE("STL ascii and binary (also binary whose header starts with 'solid')") {
    std::string a = "solid cube\n";
    for (auto& f : kCubeF)
        for (int t = 0; t < 2; ++t) {
            const int idx[3] = {f[0], f[1 + t], f[2 + t]};
            a += " facet normal 0 0 0\n  outer loop\n";
            for (int c : idx)
                a += "   vertex " + std::to_string(kCubeV[c][0]) + " " +
                     std::to_string(kCubeV[c][1]) + " " + std::to_string(kCubeV[c][2]) + "\n";
            a += "  endloop\n endfacet\n";
        }
    a += "endsolid cube\n";
    checkCube(readMesh(writeFile("a.stl", a))); // corners welded back to 8 vertices
    checkCube(readMesh(writeFile("b.stl", stlBinary("binary cube"))));
    checkCube(readMesh(writeFile("c.STL", stlBinary("solid but binary"))));
}

TEST_CASE("bad mesh files: one line naming the file and the problem") {
    checkError(tmpFile("missing.off"), "cannot open");
    checkError(writeFile("x.xyz", "OFF\n"), "unknown mesh extension");
    checkError(writeFile("empty.off", ""), "empty");
    checkError(writeFile("nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "no faces");
    checkError(writeFile("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"), "non-finite");
    checkError(writeFile("inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n"), "non-finite");
    checkError(writeFile("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
               "refers to vertex 7");
    checkError(writeFile("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
               "refers to vertex 4");
    checkError(writeFile("range0.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), "bad face corner");
    checkError(writeFile("trunc.off", offCube("OFF", "", "").substr(0, 120)), "truncated");
    checkError(writeFile("shortface.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n3 0 1 2\n"),
               "fewer than 3");
    checkError(writeFile("notoff.off", "PLY\n"), "not an OFF file");
    std::string ply = plyCube("binary_little_endian", false, false, false);
    checkError(writeFile("trunc.ply", ply.substr(0, ply.size() - 30)), "truncated");
    checkError(writeFile("trunca.ply", plyCube("ascii", false, false, false).substr(0, 300)),
               "truncated");
    std::string plyRange = plyCube("ascii", false, false, false);
    plyRange.replace(plyRange.find("4 0 2 3 1"), 9, "4 0 2 3 9");
    checkError(writeFile("range.ply", plyRange), "refers to vertex 9");
    checkError(writeFile("noheader.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"),
               "end_header");
    checkError(writeFile("trunc.stl", stlBinary("binary", 20)), "truncated");
    checkError(writeFile("tiny.stl", "abc"), "truncated");
    checkError(
        writeFile("trunca.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"),
        "truncated");
}
