#include "k10/preprocess/io/mesh_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "k10/util/input_error.hpp"
#include "mesh_reader_formats.hpp"

namespace k10 {

namespace {

std::string lowerExtension(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return "";
    std::string ext = path.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::string readWholeFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in)
        throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
    const std::streamoff size = in.tellg();
    if (size < 0)
        throw InputError(path, "cannot determine the file size (not a regular file?)");
    std::string data(size_t(size), '\0');
    in.seekg(0);
    in.read(data.data(), size);
    if (in.gcount() != size)
        throw InputError(path, "read error");
    return data;
}

// Checks shared by every format, so each parser only deals with its own syntax.
void validate(const std::string& path, const TriangleMesh& mesh) {
    if (mesh.vertices.empty())
        throw InputError(path, "mesh has no vertices");
    if (mesh.triangles.empty())
        throw InputError(path, "mesh has no faces");
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const Vec3& v = mesh.vertices[i];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            throw InputError(path, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
    const size_t n = mesh.vertices.size();
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
        for (uint32_t v : mesh.triangles[t])
            if (v >= n)
                throw InputError(path, "triangle " + std::to_string(t) + " refers to vertex " +
                                           std::to_string(v) + " but the mesh has " +
                                           std::to_string(n) + " vertices");
}

} // namespace

bool isMeshPath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".off" || ext == ".ply" || ext == ".obj" || ext == ".stl";
}

TriangleMesh readMesh(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (!isMeshPath(path))
        throw InputError(path, "unknown mesh extension '" + ext +
                                   "' (expected .off, .ply, .obj or .stl)");
    const std::string data = readWholeFile(path);
    if (data.empty())
        throw InputError(path, "file is empty");
    TriangleMesh mesh;
    if (ext == ".off")
        mesh = mesh_format::readOff(path, data);
    else if (ext == ".ply")
        mesh = mesh_format::readPly(path, data);
    else if (ext == ".obj")
        mesh = mesh_format::readObj(path, data);
    else
        mesh = mesh_format::readStl(path, data);
    validate(path, mesh);
    return mesh;
}

} // namespace k10
