#include "k10/model/model_reader.hpp"

#include <capnp/message.h>
#include <capnp/serialize.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <kj/io.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "k10/model/level_edges.hpp"
#include "k10/model/model_hash.hpp"
#include "k10/model/model_validation.hpp"
#include "k10/model/up_axis.hpp"
#include "k10/proto/model.capnp.h"
#include "k10/util/input_error.hpp"

namespace k10 {
namespace {

template <class T, class L> std::vector<T> toVector(L reader) {
    std::vector<T> out(reader.size());
    for (unsigned i = 0; i < reader.size(); ++i)
        out[i] = reader[i];
    return out;
}

class MappedFile {
  public:
    explicit MappedFile(const std::string& path) {
        fd_ = ::open(path.c_str(), O_RDONLY);
        if (fd_ < 0)
            throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
        struct stat st {};
        if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
            ::close(fd_);
            throw InputError(path, "not a regular file");
        }
        size_ = size_t(st.st_size);
        if (size_ == 0) {
            ::close(fd_);
            throw InputError(path, "empty file, not a K10 model");
        }
        data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
        if (data_ == MAP_FAILED) {
            ::close(fd_);
            throw InputError(path, "cannot map file");
        }
    }
    ~MappedFile() {
        ::munmap(data_, size_);
        ::close(fd_);
    }
    const void* data() const { return data_; }
    size_t size() const { return size_; }

  private:
    int fd_ = -1;
    void* data_ = nullptr;
    size_t size_ = 0;
};

} // namespace

Model readModel(const std::string& path) {
    MappedFile file(path);
    if (file.size() % sizeof(capnp::word) != 0)
        throw InputError(path,
                         "truncated or corrupt model file (size is not a whole number of words)");
    kj::ArrayPtr<const capnp::word> words(reinterpret_cast<const capnp::word*>(file.data()),
                                          file.size() / sizeof(capnp::word));
    Model m;
    try {
        capnp::ReaderOptions options;
        options.traversalLimitInWords = words.size() * 2 + 1024;
        options.nestingLimit = 16;
        capnp::FlatArrayMessageReader message(words, options);
        if (message.getEnd() != words.end())
            throw InputError(path, "trailing bytes after the model message");
        auto root = message.getRoot<proto::Model>();
        const uint32_t version = root.getFormatVersion();
        if (version < 1 || version > proto::MODEL_FORMAT_VERSION)
            throw InputError(path, fmt::format("model format version {} is not supported (this "
                                               "build reads versions 1 to {})",
                                               version, proto::MODEL_FORMAT_VERSION));
        m.source = root.getSource();
        m.createdBy = root.getCreatedBy();
        m.upAxis = root.getUpAxis(); // 0 (z) in files before version 3
        if (m.upAxis > kUpAxisCount - 1)
            throw InputError(path, fmt::format("up axis code {} is not one of 0..5", m.upAxis));
        auto grid = root.getGrid();
        if (grid.getDims().size() != 3 || grid.getSpacing().size() != 3 ||
            grid.getOrigin().size() != 3)
            throw InputError(path, "grid must have 3 dims, spacings and origins");
        for (unsigned a = 0; a < 3; ++a) {
            m.grid.dims[a] = grid.getDims()[a];
            m.grid.spacing[a] = grid.getSpacing()[a];
            m.grid.origin[a] = grid.getOrigin()[a];
        }
        m.kernel.radiusFactor = root.getKernel().getRadiusFactor();
        m.kernel.threshold = root.getKernel().getThreshold();
        m.kernel.fitted = root.getKernel().getFitted();
        auto balls = root.getBalls();
        m.balls.x = toVector<float>(balls.getX());
        m.balls.y = toVector<float>(balls.getY());
        m.balls.z = toVector<float>(balls.getZ());
        m.balls.radius = toVector<float>(balls.getRadius());
        m.balls.strength = toVector<float>(balls.getStrength());
        m.removedAtLevel = toVector<uint16_t>(balls.getRemovedAtLevel());
        m.parent = toVector<uint32_t>(balls.getParent());
        const size_t n = m.balls.x.size();
        if (m.balls.y.size() != n || m.balls.z.size() != n || m.balls.radius.size() != n ||
            m.balls.strength.size() != n || m.removedAtLevel.size() != n || m.parent.size() != n)
            throw InputError(path, "ball arrays have different lengths");
        for (size_t i = 0; i < n; ++i)
            if (m.parent[i] >= n)
                throw InputError(path, "ball parent index out of range");
        for (auto lr : root.getLevels()) {
            Level l;
            auto st = lr.getStats();
            l.stats.primitives = st.getPrimitives();
            l.stats.coverage = st.getCoverage();
            l.stats.iou = st.getIou();
            l.stats.hausdorffVox = st.getHausdorffVox();
            l.stats.hausdorffRel = st.getHausdorffRel();
            l.stats.b0 = st.getB0();
            l.stats.b1 = st.getB1();
            l.stats.iouBeforeRelax = st.getIouBeforeRelax();
            l.stats.measured = st.getMeasured();
            l.stats.ndevMean = st.getNdevMean();
            l.stats.ndevP95 = st.getNdevP95();
            l.stats.areaRatio = st.getAreaRatio();
            l.stats.surfaceMeasured = st.getSurfaceMeasured();
            l.edgeA = toVector<uint32_t>(lr.getEdgeA());
            l.edgeB = toVector<uint32_t>(lr.getEdgeB());
            std::vector<uint32_t> droppedA = toVector<uint32_t>(lr.getDroppedA()),
                                  droppedB = toVector<uint32_t>(lr.getDroppedB());
            if (l.edgeA.size() != l.edgeB.size() || droppedA.size() != droppedB.size())
                throw InputError(path, "level edge lists have different lengths");
            for (const auto* list : {&l.edgeA, &l.edgeB, &droppedA, &droppedB})
                for (uint32_t v : *list)
                    if (v >= n)
                        throw InputError(path, "level edge index out of range");
            if (version >= 2 && !m.levels.empty()) {
                const Level& above = m.levels.back();
                const EdgeList expected = contractEdges(above.edgeA, above.edgeB, m.removedAtLevel,
                                                        m.parent, int(m.levels.size()));
                EdgeList e = applyEdgeDifference(expected, canonicalEdges(l.edgeA, l.edgeB),
                                                 canonicalEdges(droppedA, droppedB));
                l.edgeA = std::move(e.a);
                l.edgeB = std::move(e.b);
            } else if (version >= 2 && !droppedA.empty()) {
                throw InputError(path, "level 0 cannot drop edges");
            }
            if (lr.hasKernel()) // version 5: the level's own kernel
                l.kernel = {lr.getKernel().getRadiusFactor(), lr.getKernel().getThreshold()};
            if (lr.hasStrengths())
                l.strengths = toVector<float>(lr.getStrengths());
            for (auto c : lr.getChanged()) {
                if (c.getIndex() >= n)
                    throw InputError(path, "changed ball index out of range");
                l.changed.push_back(
                    {c.getIndex(), c.getX(), c.getY(), c.getZ(), c.getRadius(), c.getStrength()});
            }
            m.levels.push_back(std::move(l));
        }
        if (m.levels.empty())
            throw InputError(path, "model has no levels");
        if (m.levels.size() > 65535)
            throw InputError(path, "too many levels");
        auto topo = root.getTopology();
        m.topology = {topo.getB0(), topo.getB1(), topo.getB2()};
        m.voxelsInside = root.getVoxelsInside();
        if (root.hasReferenceDistance()) {
            auto ref = root.getReferenceDistance();
            ReferenceDistance& r = m.reference;
            r.dims = toVector<uint32_t>(ref.getDims());
            r.origin = toVector<double>(ref.getOrigin());
            r.spacing = toVector<double>(ref.getSpacing());
            r.step = ref.getStep();
            uint64_t count = r.dims.size() == 3 ? 1 : 0;
            for (uint32_t d : r.dims)
                count *= std::min<uint32_t>(d, 4096);
            // The size is checked against the dims before anything is allocated.
            if (count == 0 || ref.getRawBytes() != count || count > (uint64_t(1) << 27))
                throw InputError(path,
                                 "reference distance field: its size does not match its dims");
            r.codes.resize(count);
            uLongf size = uLongf(count);
            auto packed = ref.getCodes();
            if (uncompress(reinterpret_cast<Bytef*>(r.codes.data()), &size, packed.begin(),
                           uLong(packed.size())) != Z_OK ||
                size != count)
                throw InputError(path, "reference distance field: corrupt compressed codes");
            const size_t row = r.dims[0];
            for (size_t i = 0; i < r.codes.size(); ++i) // undo the differences along x
                if (i % row)
                    r.codes[i] = int8_t(uint8_t(r.codes[i]) + uint8_t(r.codes[i - 1]));
            if (const char* why = referenceDistanceProblem(r); *why)
                throw InputError(path, std::string("reference distance field: ") + why);
        }
        m.contentHash = root.getContentHash();
    } catch (const kj::Exception& e) {
        // Cap'n Proto's own text names its source lines, not the problem: keep it for --verbose.
        spdlog::debug("{}: Cap'n Proto: {}", path, e.getDescription().cStr());
        throw InputError(path, "truncated or corrupt model file (its structure does not decode)");
    }
    // An old file is verified with the hash it carries, then given the BLAKE2b one, so peers
    // always compare (and fetch by) the cryptographic hash.
    const bool legacy = m.contentHash.size() == kLegacyHashDigits;
    const std::string actual = legacy ? computeLegacyContentHash(m) : computeContentHash(m);
    if (actual != m.contentHash)
        throw InputError(path, "content hash mismatch (stored " + m.contentHash + ", computed " +
                                   actual + "): the file is corrupt");
    validateModel(m, path);
    if (legacy)
        m.contentHash = computeContentHash(m);
    return m;
}

} // namespace k10
