#pragma once
// Internal to the mesh readers: one parser per format over the file's bytes, plus the small text
// scanning helpers they share. Parsers throw InputError(path, problem).
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "k10/preprocess/io/triangle_mesh.hpp"
#include "k10/util/input_error.hpp"

namespace k10::mesh_format {

TriangleMesh readOff(const std::string& path, std::string_view data);
TriangleMesh readPly(const std::string& path, std::string_view data);
TriangleMesh readObj(const std::string& path, std::string_view data);
TriangleMesh readStl(const std::string& path, std::string_view data);

// Appends the fan triangulation of a polygon (v0 v1 v2, v0 v2 v3, ...).
inline void addPolygon(TriangleMesh& mesh, const uint32_t* idx, size_t n) {
    for (size_t i = 1; i + 1 < n; ++i)
        mesh.triangles.push_back({idx[0], idx[i], idx[i + 1]});
}

// Pops the next line (without its end of line) off `rest`; false at the end of the data.
inline bool nextLine(std::string_view& rest, std::string_view& line) {
    if (rest.empty())
        return false;
    size_t end = rest.find('\n');
    line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    if (!line.empty() && line.back() == '\r')
        line.remove_suffix(1);
    return true;
}

inline std::string_view stripComment(std::string_view line, char mark = '#') {
    size_t p = line.find(mark);
    return p == std::string_view::npos ? line : line.substr(0, p);
}

inline bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

// Pops the next whitespace-separated token off `text`; false when only whitespace is left.
inline bool nextToken(std::string_view& text, std::string_view& token) {
    size_t i = 0;
    while (i < text.size() && isSpace(text[i]))
        ++i;
    if (i == text.size()) {
        text = {};
        return false;
    }
    size_t j = i;
    while (j < text.size() && !isSpace(text[j]))
        ++j;
    token = text.substr(i, j - i);
    text = text.substr(j);
    return true;
}

inline bool parseDouble(std::string_view tok, double& out) {
    if (!tok.empty() && tok[0] == '+')
        tok.remove_prefix(1);
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
    return ec == std::errc() && p == tok.data() + tok.size();
}

inline bool parseInt(std::string_view tok, int64_t& out) {
    if (!tok.empty() && tok[0] == '+')
        tok.remove_prefix(1);
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
    return ec == std::errc() && p == tok.data() + tok.size();
}

inline std::string quoted(std::string_view tok) {
    std::string s(tok.substr(0, 40));
    return "'" + s + (tok.size() > 40 ? "...'" : "'");
}

} // namespace k10::mesh_format
