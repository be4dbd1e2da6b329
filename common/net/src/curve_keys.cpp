#include "k10/net/curve_keys.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>
#include <zmq.h>

#include "k10/util/input_error.hpp"

namespace k10 {

namespace {

constexpr size_t kZ85KeyChars = 40;

std::string trim(const std::string& s) {
    size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// Reads a small text file through an already opened descriptor (at most 64 KiB: key files and
// allowlists are tiny, anything bigger is not one).
std::string readSmall(int fd, const std::string& path) {
    std::string text;
    char buf[4096];
    for (;;) {
        ssize_t n = ::read(fd, buf, sizeof(buf));
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw InputError(path, std::string("cannot read: ") + std::strerror(errno));
        }
        if (n == 0)
            break;
        text.append(buf, size_t(n));
        if (text.size() > 65536)
            throw InputError(path, "too large for a key file");
    }
    return text;
}

std::string readTextFile(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
    try {
        std::string t = readSmall(fd, path);
        ::close(fd);
        return t;
    } catch (...) {
        ::close(fd);
        throw;
    }
}

std::vector<std::string> keyLines(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        line = trim(line);
        if (!line.empty() && line[0] != '#')
            lines.push_back(line);
    }
    return lines;
}

void writeAll(int fd, const std::string& text, const std::string& path) {
    size_t done = 0;
    while (done < text.size()) {
        ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            throw InputError(path, std::string("cannot write: ") + std::strerror(errno));
        done += size_t(n);
    }
}

void writeNewFile(const std::string& path, const std::string& text, mode_t mode) {
    // O_EXCL | O_NOFOLLOW: never replaces a file, never writes through a planted link.
    int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
    if (fd < 0)
        throw InputError(path, std::string("cannot create: ") + std::strerror(errno));
    try {
        if (::fchmod(fd, mode) != 0) // the umask may have taken bits we want, never added any
            throw InputError(path, std::string("cannot set its mode: ") + std::strerror(errno));
        writeAll(fd, text, path);
        if (::fsync(fd) != 0)
            throw InputError(path, std::string("cannot write: ") + std::strerror(errno));
        ::close(fd);
    } catch (...) {
        ::close(fd);
        ::unlink(path.c_str());
        throw;
    }
}

} // namespace

bool isZ85Key(const std::string& text) {
    if (text.size() != kZ85KeyChars)
        return false;
    uint8_t bytes[32];
    return zmq_z85_decode(bytes, text.c_str()) != nullptr;
}

bool curveAvailable() {
    return zmq_has("curve") != 0;
}

CurveKeyPair generateCurveKeyPair() {
    if (!curveAvailable())
        throw std::runtime_error("this libzmq was built without CURVE");
    char pub[kZ85KeyChars + 1], sec[kZ85KeyChars + 1];
    if (zmq_curve_keypair(pub, sec) != 0)
        throw std::runtime_error(std::string("zmq_curve_keypair: ") + zmq_strerror(zmq_errno()));
    return {pub, sec};
}

void writeCurveKeyPair(const CurveKeyPair& keys, const std::string& base) {
    const std::string sec = base + ".key", pub = base + ".pub";
    writeNewFile(sec,
                 "# K10 CURVE key pair: keep this file private (mode 0600)\npublic " +
                     keys.publicKey + "\nsecret " + keys.secretKey + "\n",
                 0600);
    try {
        writeNewFile(pub, "# K10 CURVE public key\n" + keys.publicKey + "\n", 0644);
    } catch (...) {
        ::unlink(sec.c_str()); // a pair or nothing
        throw;
    }
}

CurveKeyPair readCurveKeyPair(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
    std::string text;
    try {
        struct stat st {};
        if (::fstat(fd, &st) != 0)
            throw InputError(path, std::string("cannot stat: ") + std::strerror(errno));
        if (!S_ISREG(st.st_mode))
            throw InputError(path, "is not a regular file");
        if ((st.st_mode & 077) != 0)
            throw InputError(path, "secret key file is readable or writable by group or others "
                                   "(chmod 600 it)");
        text = readSmall(fd, path);
        ::close(fd);
    } catch (...) {
        ::close(fd);
        throw;
    }
    CurveKeyPair keys;
    for (const std::string& line : keyLines(text)) {
        std::istringstream in(line);
        std::string word, key, rest;
        in >> word >> key >> rest;
        if ((word != "public" && word != "secret") || !isZ85Key(key) || !rest.empty())
            throw InputError(path, "not a K10 key file (expected 'public KEY' and 'secret KEY' "
                                   "lines of 40 Z85 characters)");
        (word == "public" ? keys.publicKey : keys.secretKey) = key;
    }
    if (keys.secretKey.empty())
        throw InputError(path, "has no secret key line");
    char derived[kZ85KeyChars + 1];
    if (zmq_curve_public(derived, keys.secretKey.c_str()) != 0)
        throw InputError(path, "secret key cannot be used");
    if (!keys.publicKey.empty() && keys.publicKey != derived)
        throw InputError(path, "public key does not belong to the secret key");
    keys.publicKey = derived;
    return keys;
}

std::string readCurvePublicKey(const std::string& path) {
    for (const std::string& line : keyLines(readTextFile(path))) {
        if (!isZ85Key(line))
            throw InputError(path, "not a public key file (expected a line of 40 Z85 "
                                   "characters; a .key file is the secret half)");
        return line;
    }
    throw InputError(path, "has no public key");
}

std::set<std::string> readCurveKeyList(const std::string& path) {
    std::error_code ec;
    std::set<std::string> keys;
    auto addFile = [&](const std::string& file) {
        for (const std::string& line : keyLines(readTextFile(file))) {
            if (!isZ85Key(line))
                throw InputError(file, "has a line that is not a public key (40 Z85 characters)");
            keys.insert(line);
        }
    };
    if (std::filesystem::is_directory(path, ec)) {
        std::vector<std::string> files;
        for (const auto& e : std::filesystem::directory_iterator(path, ec))
            if (e.path().extension() == ".pub")
                files.push_back(e.path().string());
        if (ec)
            throw InputError(path, "cannot list the folder: " + ec.message());
        for (const std::string& f : files)
            addFile(f);
    } else {
        addFile(path);
    }
    if (keys.empty())
        throw InputError(path, "holds no public keys");
    return keys;
}

} // namespace k10
