#include "k10/model/model_hash.hpp"

#include <fmt/format.h>
#include <sodium.h>
#include <stdexcept>
#include <type_traits>
#include <xxhash.h>

#include "k10/model/model_fields.hpp"

namespace k10 {
namespace {

// The content streams through one of two digests: BLAKE2b-256 (libsodium), the hash every
// model carries now, and XXH3-64, which older files carry and which only verifies them on read.
class Blake2bDigest {
  public:
    static constexpr size_t kBytes = 32;
    Blake2bDigest() {
        if (sodium_init() < 0)
            throw std::runtime_error("libsodium cannot be initialised");
        crypto_generichash_init(&state_, nullptr, 0, kBytes);
    }
    void update(const void* p, size_t n) {
        crypto_generichash_update(&state_, static_cast<const unsigned char*>(p), n);
    }
    std::string hex() {
        unsigned char out[kBytes];
        crypto_generichash_final(&state_, out, kBytes);
        char text[2 * kBytes + 1];
        sodium_bin2hex(text, sizeof(text), out, kBytes);
        return text;
    }

  private:
    crypto_generichash_state state_;
};

class Xxh3Digest {
  public:
    Xxh3Digest() : state_(XXH3_createState()) { XXH3_64bits_reset(state_); }
    ~Xxh3Digest() { XXH3_freeState(state_); }
    Xxh3Digest(const Xxh3Digest&) = delete;
    Xxh3Digest& operator=(const Xxh3Digest&) = delete;
    void update(const void* p, size_t n) { XXH3_64bits_update(state_, p, n); }
    std::string hex() { return fmt::format("{:016x}", XXH3_64bits_digest(state_)); }

  private:
    XXH3_state_t* state_;
};

template <class Digest> class Hasher {
  public:
    template <class T> void add(const T& v) { d_.update(&v, sizeof(T)); }
    template <class T> void addVector(const std::vector<T>& v) {
        add(uint64_t(v.size()));
        if (!v.empty())
            d_.update(v.data(), v.size() * sizeof(T));
    }
    void addString(const std::string& s) {
        add(uint64_t(s.size()));
        d_.update(s.data(), s.size());
    }
    template <class T> void addField(const T& field) {
        if constexpr (std::is_same_v<T, std::string>) {
            addString(field);
        } else if constexpr (std::is_same_v<T, std::vector<Level>>) {
            add(uint64_t(field.size()));
            for (const Level& level : field)
                visitLevelFields(level, [this](const char*, const auto& f, InHash inHash) {
                    // The optional per-level kernel adds nothing while absent, so a model
                    // without one keeps the hash files written before the field had.
                    using F = std::decay_t<decltype(f)>;
                    if constexpr (std::is_same_v<F, std::vector<double>> ||
                                  std::is_same_v<F, std::vector<float>>)
                        if (f.empty())
                            return;
                    if (inHash == InHash::Yes)
                        addField(f);
                });
        } else if constexpr (std::is_same_v<T, ReferenceDistance>) {
            if (!field.empty()) // absent: no bytes, as in the files before the field existed
                visitReferenceFields(field, [this](const char*, const auto& f, InHash inHash) {
                    if (inHash == InHash::Yes)
                        addField(f);
                });
        } else if constexpr (std::is_same_v<T, std::vector<ChangedBall>>) {
            add(uint64_t(field.size()));
            for (const ChangedBall& c : field)
                visitChangedBallFields(c, [this](const char*, const auto& f, InHash inHash) {
                    if (inHash == InHash::Yes)
                        addField(f);
                });
        } else if constexpr (requires {
                                 field.data();
                                 field.size();
                             }) {
            addVector(field);
        } else {
            add(field);
        }
    }
    std::string hex() { return d_.hex(); }

  private:
    Digest d_;
};

template <class Digest> std::string hashContent(const Model& m) {
    Hasher<Digest> h;
    // The same bytes, in the same order, as the field-by-field hash this replaced: scalars as
    // their bytes, lists as their length then their elements.
    auto visit = [&h](const char*, const auto& field, InHash inHash) {
        if (inHash == InHash::No)
            return;
        h.addField(field);
    };
    visitModelFields(m, visit);
    return h.hex();
}

} // namespace

std::string computeContentHash(const Model& m) {
    return hashContent<Blake2bDigest>(m);
}

std::string computeLegacyContentHash(const Model& m) {
    return hashContent<Xxh3Digest>(m);
}

} // namespace k10
