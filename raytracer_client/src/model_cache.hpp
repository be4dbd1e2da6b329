#pragma once
// The models a ray-tracer client fetched from image servers, kept by content hash under
// $XDG_CACHE_HOME/k10/ (default ~/.cache/k10/), so a restarted client on a machine without a
// shared file system does not fetch the same model again. Every file is verified (its content
// hash recomputed) before use; one that fails is removed. Fetches are written under a unique
// temporary name in the same folder and renamed into place once verified, so a crash or a
// concurrent client never leaves or sees a half-written model.
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include "k10/model/model.hpp"

namespace k10 {

class ModelCache {
  public:
    // $XDG_CACHE_HOME/k10 when XDG_CACHE_HOME is an absolute path (the XDG rule), else
    // $HOME/.cache/k10; empty when neither is usable.
    static std::string defaultDir();
    explicit ModelCache(std::string dir) : dir_(std::move(dir)) {}
    const std::string& dir() const { return dir_; }

    // A content hash is safe as a file name only if it is what k10 writes: 1-64 hex digits.
    static bool validHash(const std::string& hash);
    std::string pathFor(const std::string& hash) const { return dir_ + "/" + hash + ".k10"; }

    // The cached model of this hash, verified; nullopt when there is none. A cached file that
    // does not read back or has another hash is logged and removed, and nullopt returned.
    std::optional<Model> load(const std::string& hash);

    // One fetch in progress: chunks appended in order, then finish() verifies the bytes and
    // renames them into the cache. Destroying an unfinished fetch removes its temporary file.
    class Fetch {
      public:
        Fetch() = default;
        Fetch(Fetch&&) = delete;
        ~Fetch() { abandon(); }
        // Creates the cache folder and the temporary file; false (with why) when it cannot.
        bool start(const ModelCache& cache, const std::string& hash, std::string& why);
        bool active() const { return !tmp_.empty(); }
        const std::string& path() const { return final_; } // where finish() puts it
        void append(const void* data, size_t bytes);
        // Verified model (hash recomputed and equal to the expected one) now at its cache path;
        // throws InputError naming the file when the bytes are not that model.
        Model finish();
        void abandon();

      private:
        std::string tmp_, final_, hash_;
        std::ofstream out_;
    };

  private:
    std::string dir_;
};

} // namespace k10
