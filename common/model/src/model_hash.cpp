#include "k10/model/model_hash.hpp"

#include <fmt/format.h>
#include <type_traits>
#include <xxhash.h>

#include "k10/model/model_fields.hpp"

namespace k10 {
namespace {

class Hasher {
  public:
    Hasher() : state_(XXH3_createState()) { XXH3_64bits_reset(state_); }
    ~Hasher() { XXH3_freeState(state_); }
    template <class T> void add(const T& v) { XXH3_64bits_update(state_, &v, sizeof(T)); }
    template <class T> void addVector(const std::vector<T>& v) {
        add(uint64_t(v.size()));
        if (!v.empty())
            XXH3_64bits_update(state_, v.data(), v.size() * sizeof(T));
    }
    void addString(const std::string& s) {
        add(uint64_t(s.size()));
        XXH3_64bits_update(state_, s.data(), s.size());
    }
    template <class T> void addField(const T& field) {
        if constexpr (std::is_same_v<T, std::string>) {
            addString(field);
        } else if constexpr (std::is_same_v<T, std::vector<Level>>) {
            add(uint64_t(field.size()));
            for (const Level& level : field)
                visitLevelFields(level, [this](const char*, const auto& f, InHash inHash) {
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
    uint64_t digest() const { return XXH3_64bits_digest(state_); }

  private:
    XXH3_state_t* state_;
};

} // namespace

std::string computeContentHash(const Model& m) {
    Hasher h;
    // The same bytes, in the same order, as the field-by-field hash this replaced: scalars as
    // their bytes, lists as their length then their elements.
    auto visit = [&h](const char*, const auto& field, InHash inHash) {
        if (inHash == InHash::No)
            return;
        h.addField(field);
    };
    visitModelFields(m, visit);
    return fmt::format("{:016x}", h.digest());
}

} // namespace k10
