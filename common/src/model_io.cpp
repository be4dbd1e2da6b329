#include "k10/model_io.hpp"

#include <capnp/message.h>
#include <capnp/serialize.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <kj/io.h>
#include <sodium.h>
#include <stdexcept>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include "k10/atomic_file.hpp"
#include "k10/input_error.hpp"
#include "k10/level_edges.hpp"
#include "k10/proto/model.capnp.h"

namespace k10 {
namespace {

// The content hash streams the model's fields through one of two digests: BLAKE2b-256
// (libsodium), the hash every model carries now, which a peer cannot forge a collision for, and
// XXH3-64, which files written before it carry and which is only used to verify them on read.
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
    std::string hex() { return d_.hex(); }

  private:
    Digest d_;
};

template <class T, class L> void fillList(L builder, const std::vector<T>& values) {
    for (size_t i = 0; i < values.size(); ++i)
        builder.set(unsigned(i), values[i]);
}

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

namespace {

template <class Digest> std::string hashContent(const Model& m) {
    Hasher<Digest> h;
    h.addString(m.source);
    for (int a = 0; a < 3; ++a) {
        h.add(m.grid.dims[a]);
        h.add(m.grid.spacing[a]);
        h.add(m.grid.origin[a]);
    }
    h.add(m.kernel.radiusFactor);
    h.add(m.kernel.threshold);
    h.addVector(m.balls.x);
    h.addVector(m.balls.y);
    h.addVector(m.balls.z);
    h.addVector(m.balls.radius);
    h.addVector(m.balls.strength);
    h.addVector(m.removedAtLevel);
    h.addVector(m.parent);
    h.add(uint64_t(m.levels.size()));
    for (const Level& l : m.levels) {
        h.add(l.stats.primitives);
        h.addVector(l.edgeA);
        h.addVector(l.edgeB);
        h.add(uint64_t(l.changed.size()));
        for (const ChangedBall& c : l.changed) {
            h.add(c.index);
            h.add(c.x);
            h.add(c.y);
            h.add(c.z);
            h.add(c.radius);
            h.add(c.strength);
        }
    }
    return h.hex();
}

// Files written before the BLAKE2b hash carry a 16-digit XXH3-64 one.
constexpr size_t kLegacyHashDigits = 16;

} // namespace

std::string computeContentHash(const Model& m) {
    return hashContent<Blake2bDigest>(m);
}

void writeModel(Model& m, const std::string& path) {
    // Levels >= 1 are written as differences from the contraction of the level above, and read
    // back in canonical form: keep them canonical here too, so the hash reads back the same.
    for (size_t li = 1; li < m.levels.size(); ++li) {
        EdgeList c = canonicalEdges(m.levels[li].edgeA, m.levels[li].edgeB);
        m.levels[li].edgeA = std::move(c.a);
        m.levels[li].edgeB = std::move(c.b);
    }
    if (m.removedAtLevel.size() != m.balls.size() || m.parent.size() != m.balls.size())
        throw InputError(path, "model to write has ball arrays of different lengths");
    for (const Level& l : m.levels)
        for (size_t e = 0; e < l.edgeA.size(); ++e)
            if (l.edgeA[e] >= m.balls.size() || l.edgeB[e] >= m.balls.size())
                throw InputError(path, "model to write has an edge index out of range");
    m.contentHash = computeContentHash(m);
    capnp::MallocMessageBuilder message;
    auto root = message.initRoot<proto::Model>();
    root.setFormatVersion(proto::MODEL_FORMAT_VERSION);
    root.setSource(m.source);
    root.setCreatedBy(m.createdBy);
    auto grid = root.initGrid();
    auto dims = grid.initDims(3);
    auto spacing = grid.initSpacing(3);
    auto origin = grid.initOrigin(3);
    for (unsigned a = 0; a < 3; ++a) {
        dims.set(a, uint32_t(m.grid.dims[a]));
        spacing.set(a, m.grid.spacing[a]);
        origin.set(a, m.grid.origin[a]);
    }
    auto kernel = root.initKernel();
    kernel.setRadiusFactor(m.kernel.radiusFactor);
    kernel.setThreshold(m.kernel.threshold);
    kernel.setFitted(m.kernel.fitted);
    const unsigned n = unsigned(m.balls.size());
    auto balls = root.initBalls();
    fillList(balls.initX(n), m.balls.x);
    fillList(balls.initY(n), m.balls.y);
    fillList(balls.initZ(n), m.balls.z);
    fillList(balls.initRadius(n), m.balls.radius);
    fillList(balls.initStrength(n), m.balls.strength);
    fillList(balls.initRemovedAtLevel(n), m.removedAtLevel);
    fillList(balls.initParent(n), m.parent);
    auto levels = root.initLevels(unsigned(m.levels.size()));
    for (unsigned li = 0; li < m.levels.size(); ++li) {
        const Level& l = m.levels[li];
        auto lb = levels[li];
        auto st = lb.initStats();
        st.setPrimitives(l.stats.primitives);
        st.setCoverage(l.stats.coverage);
        st.setIou(l.stats.iou);
        st.setHausdorffVox(l.stats.hausdorffVox);
        st.setHausdorffRel(l.stats.hausdorffRel);
        st.setB0(l.stats.b0);
        st.setB1(l.stats.b1);
        st.setIouBeforeRelax(l.stats.iouBeforeRelax);
        st.setMeasured(l.stats.measured);
        if (li == 0) {
            fillList(lb.initEdgeA(unsigned(l.edgeA.size())), l.edgeA);
            fillList(lb.initEdgeB(unsigned(l.edgeB.size())), l.edgeB);
        } else {
            const Level& above = m.levels[li - 1];
            const EdgeList expected =
                contractEdges(above.edgeA, above.edgeB, m.removedAtLevel, m.parent, int(li));
            EdgeList added, dropped;
            edgeDifference(expected, EdgeList{l.edgeA, l.edgeB}, added, dropped);
            fillList(lb.initEdgeA(unsigned(added.size())), added.a);
            fillList(lb.initEdgeB(unsigned(added.size())), added.b);
            fillList(lb.initDroppedA(unsigned(dropped.size())), dropped.a);
            fillList(lb.initDroppedB(unsigned(dropped.size())), dropped.b);
        }
        auto ch = lb.initChanged(unsigned(l.changed.size()));
        for (unsigned c = 0; c < l.changed.size(); ++c) {
            ch[c].setIndex(l.changed[c].index);
            ch[c].setX(l.changed[c].x);
            ch[c].setY(l.changed[c].y);
            ch[c].setZ(l.changed[c].z);
            ch[c].setRadius(l.changed[c].radius);
            ch[c].setStrength(l.changed[c].strength);
        }
    }
    auto topo = root.initTopology();
    topo.setB0(m.topology.b0);
    topo.setB1(m.topology.b1);
    topo.setB2(m.topology.b2);
    root.setVoxelsInside(m.voxelsInside);
    root.setContentHash(m.contentHash);
    writeFdAtomically(path, [&](int fd) {
        capnp::writeMessageToFd(fd, message);
        return true;
    });
}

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
        if (version != 1 && version != proto::MODEL_FORMAT_VERSION)
            throw InputError(path, fmt::format("model format version {} is not supported (this "
                                               "build reads versions 1 to {})",
                                               version, proto::MODEL_FORMAT_VERSION));
        m.source = root.getSource();
        m.createdBy = root.getCreatedBy();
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
        m.contentHash = root.getContentHash();
    } catch (const kj::Exception& e) {
        throw InputError(path, "truncated or corrupt model file (" +
                                   std::string(e.getDescription().cStr()) + ")");
    }
    // An old file is verified with the hash it carries, then given the BLAKE2b one, so peers
    // always compare (and fetch by) the cryptographic hash.
    const bool legacy = m.contentHash.size() == kLegacyHashDigits;
    const std::string actual = legacy ? hashContent<Xxh3Digest>(m) : computeContentHash(m);
    if (actual != m.contentHash)
        throw InputError(path, "content hash mismatch (stored " + m.contentHash + ", computed " +
                                   actual + "): the file is corrupt");
    if (legacy)
        m.contentHash = computeContentHash(m);
    return m;
}

} // namespace k10
