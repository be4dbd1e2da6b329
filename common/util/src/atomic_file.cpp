#include "k10/util/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ext/stdio_filebuf.h>
#include <fcntl.h>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

std::string folderOf(const std::string& path) {
    const std::string parent = std::filesystem::path(path).parent_path().string();
    return parent.empty() ? "." : parent;
}

// A fresh file beside the target, named by mkstemp: O_CREAT | O_EXCL, so nothing planted under
// a guessed name (a symlink to another file, say) is ever opened or followed, and the name
// cannot be predicted from the process id.
struct TemporaryFile {
    std::string name;
    int fd = -1;

    explicit TemporaryFile(const std::string& path) {
        const std::string base = std::filesystem::path(path).filename().string();
        std::string pattern = folderOf(path) + "/." + base + ".tmp.XXXXXX";
        fd = ::mkstemp(pattern.data());
        if (fd < 0)
            throw std::runtime_error(
                path + ": cannot create a temporary file beside it: " + std::strerror(errno));
        name = pattern;
        // mkstemp makes the file 0600; the output gets the usual mode, as open(2) would give.
        const mode_t mask = ::umask(0);
        ::umask(mask);
        ::fchmod(fd, 0666 & ~mask);
    }
    ~TemporaryFile() {
        if (fd >= 0)
            ::close(fd);
        if (!name.empty())
            ::unlink(name.c_str());
    }
    // rename(2) replaces whatever the target is (a symlink included) without following it.
    void commitAs(const std::string& path) {
        if (std::rename(name.c_str(), path.c_str()) != 0)
            throw std::runtime_error(
                path + ": cannot rename temporary file into place: " + std::strerror(errno));
        name.clear();
    }
};

} // namespace

void checkOutputPath(const std::string& path, const std::string& flag) {
    const std::string what = flag.empty() ? path : flag + " " + path;
    if (path.empty())
        throw InputError(flag, "empty output path");
    std::error_code ec;
    const std::string folder = folderOf(path);
    const auto folderStatus = std::filesystem::status(folder, ec);
    if (ec || !std::filesystem::exists(folderStatus))
        throw InputError(what, "the folder " + folder + " does not exist");
    if (!std::filesystem::is_directory(folderStatus))
        throw InputError(what, folder + " is not a folder");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw InputError(what, "the folder " + folder + " is not writable");
    const auto target = std::filesystem::symlink_status(path, ec);
    if (!ec && std::filesystem::is_directory(target))
        throw InputError(what, "is a folder");
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    TemporaryFile tmp(path);
    {
        __gnu_cxx::stdio_filebuf<char> buffer(tmp.fd, std::ios::out | std::ios::binary);
        tmp.fd = -1; // the buffer owns and closes it
        std::ostream out(&buffer);
        write(out);
        out.flush();
        if (!out)
            throw std::runtime_error(path + ": write failed");
        if (buffer.close() == nullptr)
            throw std::runtime_error(path + ": write failed");
    }
    tmp.commitAs(path);
}

void writeFdAtomically(const std::string& path, const std::function<bool(int fd)>& write) {
    TemporaryFile tmp(path);
    bool ok = write(tmp.fd);
    const int fd = tmp.fd;
    tmp.fd = -1;
    if (::close(fd) != 0)
        ok = false;
    if (!ok)
        throw std::runtime_error(path + ": write failed");
    tmp.commitAs(path);
}

} // namespace k10
