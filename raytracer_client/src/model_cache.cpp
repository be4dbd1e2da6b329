#include "model_cache.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <vector>

#include "k10/model/model_reader.hpp"
#include "k10/util/input_error.hpp"

namespace k10 {

std::string ModelCache::defaultDir() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    if (xdg && xdg[0] == '/')
        return std::string(xdg) + "/k10";
    const char* home = std::getenv("HOME");
    if (home && home[0] == '/')
        return std::string(home) + "/.cache/k10";
    return {};
}

bool ModelCache::validHash(const std::string& hash) {
    return !hash.empty() && hash.size() <= 64 &&
           hash.find_first_not_of("0123456789abcdef") == std::string::npos;
}

std::optional<Model> ModelCache::load(const std::string& hash) {
    if (dir_.empty() || !validHash(hash))
        return std::nullopt;
    std::string path = pathFor(hash);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return std::nullopt;
    std::string problem;
    try {
        Model m = readModel(path); // recomputes the content hash and refuses a mismatch
        if (m.contentHash == hash)
            return m;
        problem = "it holds model " + m.contentHash;
    } catch (const InputError& e) {
        problem = e.what();
    }
    spdlog::warn("cached model {} is corrupt ({}): removed, fetching it again", path, problem);
    std::filesystem::remove(path, ec);
    return std::nullopt;
}

bool ModelCache::Fetch::start(const ModelCache& cache, const std::string& hash, std::string& why) {
    abandon();
    if (cache.dir().empty()) {
        why = "neither XDG_CACHE_HOME nor HOME is set";
        return false;
    }
    if (!validHash(hash)) {
        why = "the model hash '" + hash.substr(0, 80) + "' is not a hex digest";
        return false;
    }
    std::error_code ec;
    std::filesystem::create_directories(cache.dir(), ec);
    if (ec) {
        why = "cannot create " + cache.dir() + ": " + ec.message();
        return false;
    }
    std::string pattern = cache.pathFor(hash) + ".part-XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    int fd = ::mkstemp(name.data());
    if (fd < 0) {
        why = "cannot create a file in " + cache.dir() + ": " + std::strerror(errno);
        return false;
    }
    ::close(fd);
    tmp_ = name.data();
    final_ = cache.pathFor(hash);
    hash_ = hash;
    out_ = std::ofstream(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) {
        why = "cannot write " + tmp_;
        abandon();
        return false;
    }
    return true;
}

void ModelCache::Fetch::append(const void* data, size_t bytes) {
    out_.write(static_cast<const char*>(data), std::streamsize(bytes));
}

Model ModelCache::Fetch::finish() {
    out_.close();
    if (!out_) {
        std::string path = tmp_;
        abandon();
        throw InputError(path, "cannot write the fetched model");
    }
    Model m;
    try {
        m = readModel(tmp_);
    } catch (const InputError&) {
        abandon();
        throw;
    }
    if (m.contentHash != hash_) {
        std::string got = m.contentHash;
        abandon();
        throw InputError(final_, "fetched model has hash " + got + ", expected " + hash_);
    }
    // Readers only ever see the verified whole file: rename is atomic within the folder.
    if (std::rename(tmp_.c_str(), final_.c_str()) != 0) {
        std::string why = std::strerror(errno);
        abandon();
        throw InputError(final_, "cannot move the fetched model into the cache: " + why);
    }
    tmp_.clear();
    return m;
}

void ModelCache::Fetch::abandon() {
    if (out_.is_open())
        out_.close();
    if (!tmp_.empty())
        std::remove(tmp_.c_str());
    tmp_.clear();
}

} // namespace k10
