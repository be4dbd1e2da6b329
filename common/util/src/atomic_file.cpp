#include "k10/util/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace k10 {
namespace {

std::string temporaryNameFor(const std::string& path) {
    return path + ".tmp." + std::to_string(::getpid());
}

void commit(const std::string& tmp, const std::string& path) {
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": cannot rename temporary file into place: " + why);
    }
}

} // namespace

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    const std::string tmp = temporaryNameFor(path);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            throw std::runtime_error(path + ": cannot open for writing");
        try {
            write(out);
            out.flush();
        } catch (...) {
            out.close();
            std::remove(tmp.c_str());
            throw;
        }
        if (!out) {
            out.close();
            std::remove(tmp.c_str());
            throw std::runtime_error(path + ": write failed");
        }
    }
    commit(tmp, path);
}

void writeFdAtomically(const std::string& path, const std::function<bool(int fd)>& write) {
    const std::string tmp = temporaryNameFor(path);
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
        throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    bool ok = false;
    try {
        ok = write(fd);
    } catch (...) {
        ::close(fd);
        std::remove(tmp.c_str());
        throw;
    }
    if (::close(fd) != 0)
        ok = false;
    if (!ok) {
        std::remove(tmp.c_str());
        throw std::runtime_error(path + ": write failed");
    }
    commit(tmp, path);
}

} // namespace k10
