// PLY: ascii, binary_little_endian and binary_big_endian. The vertex element gives x, y, z (any
// scalar type); the face element's list "vertex_indices" (or "vertex_index") gives polygons.
// Every other element and property is read past according to its declared type, so files with
// normals, colours, confidence or extra elements load as well.
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "mesh_reader_formats.hpp"

namespace k10::mesh_format {

namespace {

enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool scalarFromName(std::string_view n, Scalar& s) {
    if (n == "char" || n == "int8")
        s = Scalar::Int8;
    else if (n == "uchar" || n == "uint8")
        s = Scalar::UInt8;
    else if (n == "short" || n == "int16")
        s = Scalar::Int16;
    else if (n == "ushort" || n == "uint16")
        s = Scalar::UInt16;
    else if (n == "int" || n == "int32")
        s = Scalar::Int32;
    else if (n == "uint" || n == "uint32")
        s = Scalar::UInt32;
    else if (n == "float" || n == "float32")
        s = Scalar::Float32;
    else if (n == "double" || n == "float64")
        s = Scalar::Float64;
    else
        return false;
    return true;
}

size_t scalarSize(Scalar s) {
    switch (s) {
    case Scalar::Int8:
    case Scalar::UInt8:
        return 1;
    case Scalar::Int16:
    case Scalar::UInt16:
        return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32:
        return 4;
    case Scalar::Float64:
        return 8;
    }
    return 0;
}

struct Property {
    std::string name;
    bool isList = false;
    Scalar countType = Scalar::UInt8;
    Scalar type = Scalar::Float32;
};

struct Element {
    std::string name;
    int64_t count = 0;
    std::vector<Property> properties;
};

enum class Encoding { Ascii, Little, Big };

// Reads scalars from the body in the file's encoding; throws "truncated" past the end.
class BodyReader {
  public:
    BodyReader(const std::string& path, std::string_view body, Encoding enc)
        : path_(path), body_(body), enc_(enc) {}

    double read(Scalar s) {
        if (enc_ == Encoding::Ascii) {
            std::string_view tok;
            double v = 0;
            if (!nextToken(body_, tok))
                truncated();
            if (!parseDouble(tok, v))
                throw InputError(path_, "bad number " + quoted(tok) + " in PLY data");
            return v;
        }
        const size_t n = scalarSize(s);
        if (pos_ + n > body_.size())
            truncated();
        unsigned char b[8];
        std::memcpy(b, body_.data() + pos_, n);
        pos_ += n;
        const bool fileLittle = enc_ == Encoding::Little;
        if (fileLittle != (std::endian::native == std::endian::little))
            for (size_t i = 0; i < n / 2; ++i)
                std::swap(b[i], b[n - 1 - i]);
        switch (s) {
        case Scalar::Int8:
            return double(int8_t(b[0]));
        case Scalar::UInt8:
            return double(b[0]);
        case Scalar::Int16: {
            int16_t v;
            std::memcpy(&v, b, 2);
            return v;
        }
        case Scalar::UInt16: {
            uint16_t v;
            std::memcpy(&v, b, 2);
            return v;
        }
        case Scalar::Int32: {
            int32_t v;
            std::memcpy(&v, b, 4);
            return v;
        }
        case Scalar::UInt32: {
            uint32_t v;
            std::memcpy(&v, b, 4);
            return v;
        }
        case Scalar::Float32: {
            float v;
            std::memcpy(&v, b, 4);
            return v;
        }
        case Scalar::Float64: {
            double v;
            std::memcpy(&v, b, 8);
            return v;
        }
        }
        return 0;
    }
    size_t remainingBytes() const { return body_.size() - pos_; }
    bool ascii() const { return enc_ == Encoding::Ascii; }
    [[noreturn]] void truncated() const {
        throw InputError(path_, "file ends inside the PLY data (truncated)");
    }

  private:
    const std::string& path_;
    std::string_view body_;
    size_t pos_ = 0;
    Encoding enc_;
};

int64_t listCount(const std::string& path, double v) {
    if (!(v >= 0) || v != std::floor(v) || v > 1e6)
        throw InputError(path, "bad list length in PLY data");
    return int64_t(v);
}

} // namespace

TriangleMesh readPly(const std::string& path, std::string_view data) {
    std::string_view rest = data, line, tok;
    if (!nextLine(rest, line) || line != "ply")
        throw InputError(path, "not a PLY file (no 'ply' line)");
    Encoding enc = Encoding::Ascii;
    bool haveFormat = false, ended = false;
    std::vector<Element> elements;
    while (nextLine(rest, line)) {
        std::string_view words = line;
        if (!nextToken(words, tok))
            continue;
        if (tok == "comment" || tok == "obj_info")
            continue;
        if (tok == "end_header") {
            ended = true;
            break;
        }
        if (tok == "format") {
            if (!nextToken(words, tok))
                throw InputError(path, "PLY format line without a format");
            if (tok == "ascii")
                enc = Encoding::Ascii;
            else if (tok == "binary_little_endian")
                enc = Encoding::Little;
            else if (tok == "binary_big_endian")
                enc = Encoding::Big;
            else
                throw InputError(path, "unknown PLY format " + quoted(tok));
            haveFormat = true;
        } else if (tok == "element") {
            Element e;
            std::string_view name, count;
            if (!nextToken(words, name) || !nextToken(words, count) || !parseInt(count, e.count) ||
                e.count < 0)
                throw InputError(path, "bad PLY element line " + quoted(line));
            e.name = std::string(name);
            elements.push_back(std::move(e));
        } else if (tok == "property") {
            if (elements.empty())
                throw InputError(path, "PLY property before any element");
            Property p;
            std::string_view t, name;
            if (!nextToken(words, t))
                throw InputError(path, "bad PLY property line");
            if (t == "list") {
                std::string_view ct, it;
                p.isList = true;
                if (!nextToken(words, ct) || !nextToken(words, it) || !nextToken(words, name) ||
                    !scalarFromName(ct, p.countType) || !scalarFromName(it, p.type))
                    throw InputError(path, "bad PLY list property " + quoted(line));
            } else if (!scalarFromName(t, p.type) || !nextToken(words, name)) {
                throw InputError(path, "bad PLY property " + quoted(line));
            }
            p.name = std::string(name);
            elements.back().properties.push_back(std::move(p));
        } else {
            throw InputError(path, "unknown PLY header line " + quoted(line));
        }
    }
    if (!ended)
        throw InputError(path, "PLY header has no end_header (truncated)");
    if (!haveFormat)
        throw InputError(path, "PLY header has no format line");

    BodyReader in(path, rest, enc);
    TriangleMesh mesh;
    bool sawVertices = false;
    std::vector<double> values;
    std::vector<uint32_t> poly;
    for (const Element& e : elements) {
        // A declared count the data cannot hold means a corrupt header, not a huge allocation.
        size_t minBytes = 0;
        for (const Property& p : e.properties)
            minBytes += scalarSize(p.isList ? p.countType : p.type);
        const size_t minEach = in.ascii() ? 2 * e.properties.size() : minBytes;
        if (minEach > 0 && size_t(e.count) > in.remainingBytes() / minEach + 1)
            in.truncated();

        const bool isVertex = e.name == "vertex", isFace = e.name == "face";
        int ix = -1, iy = -1, iz = -1, ilist = -1;
        for (size_t k = 0; k < e.properties.size(); ++k) {
            const Property& p = e.properties[k];
            if (isVertex && !p.isList) {
                if (p.name == "x")
                    ix = int(k);
                if (p.name == "y")
                    iy = int(k);
                if (p.name == "z")
                    iz = int(k);
            }
            if (isFace && p.isList && (p.name == "vertex_indices" || p.name == "vertex_index"))
                ilist = int(k);
        }
        if (isVertex) {
            if (ix < 0 || iy < 0 || iz < 0)
                throw InputError(path, "PLY vertex element lacks x, y or z");
            sawVertices = true;
            mesh.vertices.reserve(size_t(e.count));
        }
        if (isFace && ilist < 0)
            throw InputError(path, "PLY face element has no vertex_indices list");
        values.resize(e.properties.size());
        for (int64_t r = 0; r < e.count; ++r) {
            for (size_t k = 0; k < e.properties.size(); ++k) {
                const Property& p = e.properties[k];
                if (!p.isList) {
                    values[k] = in.read(p.type);
                    continue;
                }
                const int64_t n = listCount(path, in.read(p.countType));
                const bool keep = int(k) == ilist;
                if (keep)
                    poly.clear();
                for (int64_t j = 0; j < n; ++j) {
                    const double v = in.read(p.type);
                    if (!keep)
                        continue;
                    if (!(v >= 0) || v >= double(mesh.vertices.size()) || !sawVertices)
                        throw InputError(path,
                                         "face " + std::to_string(r) + " refers to vertex " +
                                             std::to_string(int64_t(v)) + " but the mesh has " +
                                             std::to_string(mesh.vertices.size()) + " vertices");
                    poly.push_back(uint32_t(v));
                }
                if (keep) {
                    if (n < 3)
                        throw InputError(path, "face " + std::to_string(r) + " has " +
                                                   std::to_string(n) +
                                                   " vertices (at least 3 needed)");
                    addPolygon(mesh, poly.data(), poly.size());
                }
            }
            if (isVertex)
                mesh.vertices.push_back(
                    {values[size_t(ix)], values[size_t(iy)], values[size_t(iz)]});
        }
    }
    return mesh;
}

} // namespace k10::mesh_format
