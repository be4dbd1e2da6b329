// The model's field list (model_fields.hpp) against the hash, the writer and the reader: every
// listed field survives a write and a read, every field the hash covers changes the hash, and
// the others do not.
#include <doctest/doctest.h>

#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <type_traits>
#include <unistd.h>

#include "k10/model/model_fields.hpp"
#include "k10/model/model_hash.hpp"
#include "k10/model/model_reader.hpp"
#include "k10/model/model_writer.hpp"
#include "k10/preprocess/pipeline/build_pipeline.hpp"

using namespace k10;

namespace {

// Every leaf field of a model as "name=value" lines, in list order.
struct Flatten {
    std::vector<std::string>& out;
    std::string prefix;
    template <class T> void operator()(const char* name, const T& field, InHash) const {
        const std::string full = prefix + name;
        if constexpr (std::is_same_v<T, std::vector<Level>>) {
            for (size_t i = 0; i < field.size(); ++i)
                visitLevelFields(field[i], Flatten{out, fmt::format("{}[{}].", full, i)});
        } else if constexpr (std::is_same_v<T, std::vector<ChangedBall>>) {
            for (size_t i = 0; i < field.size(); ++i)
                visitChangedBallFields(field[i], Flatten{out, fmt::format("{}[{}].", full, i)});
        } else if constexpr (std::is_same_v<T, ReferenceDistance>) {
            visitReferenceFields(field, Flatten{out, full + "."});
        } else if constexpr (std::is_same_v<T, std::string> || std::is_arithmetic_v<T>) {
            out.push_back(fmt::format("{}={}", full, field));
        } else {
            out.push_back(fmt::format("{}=[{}]", full, fmt::join(field, ",")));
        }
    }
};

std::vector<std::string> flatten(const Model& m) {
    std::vector<std::string> out;
    visitModelFields(m, Flatten{out, ""});
    return out;
}

// Changes the `target`-th leaf field a visit meets (counting with `seen`); records its name.
struct Perturb {
    int target;
    int& seen;
    std::string& name;
    InHash& inHash;
    template <class T> void operator()(const char* fieldName, T& field, InHash h) const {
        if constexpr (std::is_same_v<T, std::vector<Level>>) {
            if (!field.empty()) // the coarsest level: it has relaxed balls and edges to change
                visitLevelFields(field.back(), *this);
        } else if constexpr (std::is_same_v<T, std::vector<ChangedBall>>) {
            if (!field.empty())
                visitChangedBallFields(field.front(), *this);
        } else if constexpr (std::is_same_v<T, ReferenceDistance>) {
            visitReferenceFields(field, *this);
        } else if (seen++ == target) {
            name = fieldName;
            inHash = h;
            if constexpr (std::is_same_v<T, std::string>)
                field += "+";
            else if constexpr (std::is_same_v<T, bool>)
                field = !field;
            else if constexpr (std::is_arithmetic_v<T>)
                field = T(field + 1);
            else if (field.empty())
                field.push_back(1);
            else
                field.front() = typename T::value_type(field.front() + 1);
        }
    }
};

Model builtModel() {
    BuildRequest request;
    request.input = "synth:torus";
    request.inputOptions.resolution = 28;
    request.showProgress = false;
    request.pyramid.quiet = true;
    request.createdBy = "test_model_fields";
    return buildModel(request).model;
}

} // namespace

TEST_CASE("every listed model field survives a write and a read") {
    Model m = builtModel();
    REQUIRE(m.levelCount() >= 2);
    bool anyChanged = false;
    for (const Level& l : m.levels)
        anyChanged = anyChanged || !l.changed.empty();
    CHECK(anyChanged); // relaxation moved balls, so the changed-ball fields are exercised
    const auto path =
        std::filesystem::temp_directory_path() / fmt::format("k10_fields_{}.k10", ::getpid());
    writeModel(m, path.string());
    const Model r = readModel(path.string());
    std::filesystem::remove(path);
    const auto written = flatten(m), read = flatten(r);
    REQUIRE(written.size() == read.size());
    for (size_t i = 0; i < written.size(); ++i)
        CHECK(written[i] == read[i]);
}

TEST_CASE("the hash covers exactly the fields listed as hashed") {
    const Model base = builtModel();
    const std::string baseHash = computeContentHash(base);
    int hashed = 0, unhashed = 0;
    for (int target = 0;; ++target) {
        Model m = base;
        int seen = 0;
        std::string name;
        InHash inHash = InHash::No;
        visitModelFields(m, Perturb{target, seen, name, inHash});
        if (name.empty())
            break; // past the last field
        const bool changed = computeContentHash(m) != baseHash;
        CHECK_MESSAGE(changed == (inHash == InHash::Yes), name);
        (inHash == InHash::Yes ? hashed : unhashed)++;
    }
    CHECK(hashed >= 20);
    CHECK(unhashed >= 10);
}
