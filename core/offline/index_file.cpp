#include "kinedex/core/offline/index_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

#include "kinedex/core/offline/atomic_file.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex {
namespace {

constexpr char kMagic[8] = {'K', 'I', 'N', 'E', 'D', 'E', 'X', '\n'};
constexpr std::uint32_t tag(const char (&t)[5]) {
    return static_cast<std::uint32_t>(t[0]) | static_cast<std::uint32_t>(t[1]) << 8 |
           static_cast<std::uint32_t>(t[2]) << 16 | static_cast<std::uint32_t>(t[3]) << 24;
}
constexpr std::uint32_t kMotionTag = tag("MOTN");
constexpr std::uint32_t kSetTags[kSetCount] = {tag("SEG0"), tag("SEG1"), tag("SEG2")};
constexpr std::uint32_t kTemplateTag = tag("TPL1");
constexpr std::uint32_t kDirectionTag = tag("DIR1");
constexpr std::uint32_t kHandTag = tag("HND1");
constexpr std::uint32_t kGaitTag = tag("GAI1");
constexpr std::uint32_t kStepTag = tag("STP1");
constexpr std::uint32_t kSwingTag = tag("SWG1");

class Writer {
public:
    std::string bytes;
    void u32(std::uint32_t v) { raw(&v, 4); }
    void u64(std::uint64_t v) { raw(&v, 8); }
    void f64(double v) { raw(&v, 8); }
    void varint(std::uint64_t v) {
        while (v >= 0x80) {
            bytes += static_cast<char>((v & 0x7f) | 0x80);
            v >>= 7;
        }
        bytes += static_cast<char>(v);
    }
    void raw(const void* p, std::size_t n) { bytes.append(static_cast<const char*>(p), n); }
};

class Reader {
public:
    Reader(const std::string& path, std::string_view data, std::size_t base) : path_(path), d_(data), base_(base) {}
    [[noreturn]] void fail(const std::string& msg) const { fail_at_byte(path_, base_ + pos_, msg); }
    void need(std::size_t n) const {
        if (d_.size() - pos_ < n) fail("truncated (index file damaged)");
    }
    std::uint32_t u32() {
        std::uint32_t v;
        read(&v, 4);
        return v;
    }
    std::uint64_t u64() {
        std::uint64_t v;
        read(&v, 8);
        return v;
    }
    double f64() {
        double v;
        read(&v, 8);
        return v;
    }
    std::uint64_t varint() {
        std::uint64_t v = 0;
        for (int shift = 0; shift < 64; shift += 7) {
            need(1);
            auto b = static_cast<unsigned char>(d_[pos_++]);
            v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
            if (!(b & 0x80)) return v;
        }
        fail("malformed number (index file damaged)");
    }
    std::string_view take(std::size_t n) {
        need(n);
        auto s = d_.substr(pos_, n);
        pos_ += n;
        return s;
    }
    bool done() const { return pos_ == d_.size(); }
    std::size_t remaining() const { return d_.size() - pos_; }
    std::size_t pos() const { return pos_; }

private:
    void read(void* p, std::size_t n) {
        need(n);
        std::memcpy(p, d_.data() + pos_, n);
        pos_ += n;
    }
    const std::string& path_;
    std::string_view d_;
    std::size_t base_;
    std::size_t pos_ = 0;
};

std::string motion_section(const Index& index) {
    Writer w;
    w.varint(index.motions.size());
    for (const auto& m : index.motions) {
        w.varint(m.path.size());
        w.raw(m.path.data(), m.path.size());
        w.varint(static_cast<std::uint64_t>(m.frames));
        w.f64(m.fps);
    }
    return w.bytes;
}

std::string set_section(const SetIndex& set) {
    Writer w;
    for (const auto& seq : set.segments) {
        w.varint(seq.size());
        for (const Segment& s : seq) {
            w.varint(static_cast<std::uint64_t>(s.length));
            w.varint(s.code);
        }
    }
    return w.bytes;
}

// Per motion its run count, then per run its length and the features that changed from
// the previous run's code (0 before the first), one byte each: the feature's number, and
// 0x40 when another follows; 0x80 alone for none. Mostly one feature flips, so a run costs
// two bytes, where the changed bits as one number took four (the high features).
constexpr unsigned char kMoreChanges = 0x40, kNoChange = 0x80;

std::string runs_section(const std::vector<std::vector<TemplateRun>>& motions) {
    Writer w;
    for (const auto& runs : motions) {
        w.varint(runs.size());
        TemplateCode previous = 0;
        for (const TemplateRun& r : runs) {
            w.varint(static_cast<std::uint64_t>(r.length));
            TemplateCode changed = r.code ^ previous;
            if (changed == 0) w.bytes += static_cast<char>(kNoChange);
            while (changed != 0) {
                const int f = std::countr_zero(changed);
                changed &= changed - 1;
                w.bytes += static_cast<char>(f | (changed != 0 ? kMoreChanges : 0));
            }
            previous = r.code;
        }
    }
    return w.bytes;
}

std::string template_section(const Index& index) {
    return runs_section(index.templates);
}

// `features` bits a run's code may hold; `what` names them in errors.
std::vector<std::vector<TemplateRun>> read_runs_section(Reader& p, const Index& index, int features,
                                                        const std::string& what) {
    std::vector<std::vector<TemplateRun>> out;
    for (const auto& m : index.motions) {
        const std::uint64_t n = p.varint();
        if (n > static_cast<std::uint64_t>(m.frames)) p.fail("more " + what + " runs than frames");
        if (n > p.remaining() / 2) p.fail("more " + what + " runs than the section holds");  // two bytes a run at least
        std::vector<TemplateRun> runs(static_cast<std::size_t>(n));
        std::int64_t frames = 0;
        TemplateCode previous = 0;
        for (TemplateRun& r : runs) {
            const std::uint64_t length = p.varint();
            if (length == 0 || length > static_cast<std::uint64_t>(m.frames - frames))
                p.fail(what + " run length out of range");
            r.length = static_cast<std::int32_t>(length);
            r.code = previous;
            for (unsigned char b = kMoreChanges; b & kMoreChanges;) {
                b = static_cast<unsigned char>(p.take(1)[0]);
                if (b == kNoChange) break;
                if ((b & 0x3F) >= features || (b & 0x80)) p.fail(what + " change out of range");
                r.code ^= TemplateCode{1} << (b & 0x3F);
            }
            previous = r.code;
            frames += r.length;
        }
        if (frames != m.frames) p.fail(what + " runs do not cover the motion's frames");
        out.push_back(std::move(runs));
    }
    if (!p.done()) p.fail("trailing bytes in section");
    return out;
}

std::uint32_t crc_of(std::string_view bytes) {
    return static_cast<std::uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

// The CRC of the bytes written since `from`.
void seal(Writer& w, std::size_t from) {
    w.u32(crc_of(std::string_view(w.bytes).substr(from)));
}

void add_section(Writer& w, std::uint32_t t, const std::string& payload) {
    const std::size_t at = w.bytes.size();
    w.u32(t);
    w.u64(payload.size());
    w.u32(crc_of(payload));
    seal(w, at);
    w.raw(payload.data(), payload.size());
}

constexpr std::size_t kFileHeader = 20, kSectionHeader = 20;

void read_motion_table(Reader& p, Index& index) {
    const std::uint64_t n = p.varint();
    // A motion takes ten bytes at least: its path's length, its frame count, its rate.
    if (n > p.remaining() / 10) p.fail("motion count out of range");
    index.motions.reserve(static_cast<std::size_t>(n));
    for (std::uint64_t i = 0; i < n; ++i) {
        IndexedMotion m;
        m.path = std::string(p.take(static_cast<std::size_t>(std::min<std::uint64_t>(p.varint(), SIZE_MAX))));
        const std::uint64_t frames = p.varint();
        if (frames > static_cast<std::uint64_t>(kMaxIndexedFrames))
            p.fail("motion " + std::to_string(i) + " has " + std::to_string(frames) +
                   " frames, more than an index holds");
        m.frames = static_cast<std::int32_t>(frames);
        m.fps = p.f64();
        if (!(m.fps > 0 && m.fps <= kMaxIndexedFps)) p.fail("motion " + std::to_string(i) + " has a bad frame rate");
        index.motions.push_back(std::move(m));
    }
    if (!p.done()) p.fail("trailing bytes in section");
}

void read_set_section(Reader& p, Index& index, int s) {
    SetIndex& set = index.sets[s];
    set.present = true;
    set.segments.reserve(index.motions.size());
    for (const auto& m : index.motions) {
        const std::uint64_t n = p.varint();
        if (n > static_cast<std::uint64_t>(m.frames)) p.fail("more segments than frames");
        if (n > p.remaining() / 2) p.fail("more segments than the section holds");  // two bytes a segment at least
        SegmentSequence seq(static_cast<std::size_t>(n));
        std::int64_t start = 0;
        for (auto& seg : seq) {
            const std::uint64_t length = p.varint();
            if (length == 0 || length > static_cast<std::uint64_t>(m.frames) - static_cast<std::uint64_t>(start))
                p.fail("segment length out of range");
            seg.start = static_cast<std::int32_t>(start);
            seg.length = static_cast<std::int32_t>(length);
            const std::uint64_t code = p.varint();
            if (code >> kSetSize[s]) p.fail("feature vector out of range");
            seg.code = static_cast<FeatureCode>(code);
            start += seg.length;
        }
        if (start != m.frames) p.fail("segments do not cover the motion's frames");
        set.segments.push_back(std::move(seq));
    }
    if (!p.done()) p.fail("trailing bytes in section");
    rebuild_lists(set, kSetSize[s]);
}

}  // namespace

std::string encode_index(const Index& index) {
    for (const auto& m : index.motions) {
        if (m.frames < 0 || m.frames > kMaxIndexedFrames)
            fail_in_file(m.path, std::to_string(m.frames) + " frames: an index holds motions of at most " +
                                     std::to_string(kMaxIndexedFrames));
        if (!(m.fps > 0 && m.fps <= kMaxIndexedFps)) fail_in_file(m.path, "frame rate out of range for an index");
    }
    Writer w;
    w.raw(kMagic, sizeof kMagic);
    w.u32(kIndexFormatVersion);
    std::uint32_t count = 1 + index.has_templates + index.has_directions + index.has_hands + index.has_gait +
                          index.has_steps + index.has_swings;
    for (const auto& s : index.sets) count += s.present;
    w.u32(count);
    seal(w, 0);
    add_section(w, kMotionTag, motion_section(index));
    for (int s = 0; s < kSetCount; ++s)
        if (index.sets[s].present) add_section(w, kSetTags[s], set_section(index.sets[s]));
    if (index.has_templates) add_section(w, kTemplateTag, template_section(index));
    if (index.has_directions) add_section(w, kDirectionTag, runs_section(index.directions));
    if (index.has_hands) add_section(w, kHandTag, runs_section(index.hands));
    if (index.has_gait) add_section(w, kGaitTag, runs_section(index.gait));
    if (index.has_steps) add_section(w, kStepTag, runs_section(index.steps));
    if (index.has_swings) add_section(w, kSwingTag, runs_section(index.swings));
    return w.bytes;
}

std::size_t template_section_bytes(const Index& index) {
    return index.has_templates ? template_section(index).size() + kSectionHeader : 0;
}

std::size_t direction_section_bytes(const Index& index) {
    return index.has_directions ? runs_section(index.directions).size() + kSectionHeader : 0;
}

std::size_t hand_section_bytes(const Index& index) {
    return index.has_hands ? runs_section(index.hands).size() + kSectionHeader : 0;
}

std::size_t gait_section_bytes(const Index& index) {
    return index.has_gait ? runs_section(index.gait).size() + kSectionHeader : 0;
}

std::size_t step_section_bytes(const Index& index) {
    return index.has_steps ? runs_section(index.steps).size() + kSectionHeader : 0;
}

std::size_t swing_section_bytes(const Index& index) {
    return index.has_swings ? runs_section(index.swings).size() + kSectionHeader : 0;
}

std::array<std::size_t, kSetCount> set_section_bytes(const Index& index) {
    std::array<std::size_t, kSetCount> out{};
    for (int s = 0; s < kSetCount; ++s)
        if (index.sets[s].present) out[s] = set_section(index.sets[s]).size() + kSectionHeader;
    return out;
}

Index decode_index(const std::string& path, std::string_view bytes) {
    Reader r(path, bytes, 0);
    if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
        fail_at_byte(path, 0, "not a kinedex index (bad magic)");
    r.take(sizeof kMagic);
    const std::uint32_t version = r.u32();
    if (version != kIndexFormatVersion)
        fail_at_byte(path, 8,
                     "index format version " + std::to_string(version) + ", this kinedex reads version " +
                         std::to_string(kIndexFormatVersion) + " (rebuild the index)");
    const std::uint32_t count = r.u32();
    if (r.u32() != crc_of(bytes.substr(0, kFileHeader - 4)))
        fail_at_byte(path, 0, "header checksum mismatch (index file damaged)");
    // Each section has a header: a count beyond what the file holds is damage.
    if (count > (bytes.size() - kFileHeader) / kSectionHeader)
        fail_at_byte(path, 12, "section count out of range (index file damaged)");
    Index index;
    bool have_motions = false;
    std::vector<std::uint32_t> seen;
    for (std::uint32_t k = 0; k < count; ++k) {
        const std::size_t at = r.pos();
        const std::uint32_t t = r.u32();
        const std::uint64_t len = r.u64();
        const std::uint32_t crc = r.u32();
        if (r.u32() != crc_of(bytes.substr(at, kSectionHeader - 4)))
            fail_at_byte(path, at, "section header checksum mismatch (index file damaged)");
        if (len > r.remaining()) fail_at_byte(path, at, "section longer than the file (index file truncated)");
        std::string_view payload = r.take(static_cast<std::size_t>(len));
        if (crc_of(payload) != crc) fail_at_byte(path, at, "checksum mismatch (index file damaged)");
        if (std::find(seen.begin(), seen.end(), t) != seen.end())
            fail_at_byte(path, at, "a section repeated (index file damaged)");
        seen.push_back(t);
        Reader p(path, payload, at + kSectionHeader);
        if (!have_motions && t != kMotionTag) fail_at_byte(path, at, "a section before the motion table");
        if (t == kMotionTag) {
            read_motion_table(p, index);
            have_motions = true;
            continue;
        }
        if (t == kTemplateTag) {
            index.templates = read_runs_section(p, index, kTemplateFeatureCount, "39-feature");
            index.has_templates = true;
            continue;
        }
        if (t == kDirectionTag) {
            index.directions = read_runs_section(p, index, kDirectionFeatureCount, "direction-feature");
            index.has_directions = true;
            continue;
        }
        if (t == kHandTag) {
            index.hands = read_runs_section(p, index, kHandFeatureCount, "hand-feature");
            index.has_hands = true;
            continue;
        }
        if (t == kGaitTag) {
            index.gait = read_runs_section(p, index, kGaitFeatureCount, "gait-feature");
            index.has_gait = true;
            continue;
        }
        if (t == kStepTag) {
            index.steps = read_runs_section(p, index, kCadenceFeatureCount, "quick-step");
            index.has_steps = true;
            continue;
        }
        if (t == kSwingTag) {
            index.swings = read_runs_section(p, index, kSwingFeatureCount, "forearm-swing");
            index.has_swings = true;
            continue;
        }
        for (int s = 0; s < kSetCount; ++s)
            if (t == kSetTags[s]) read_set_section(p, index, s);
        // Unknown sections of later minor versions are skipped.
    }
    if (!have_motions) fail_in_file(path, "no motion table (index file damaged)");
    if (!r.done()) r.fail("trailing bytes after the last section");
    return index;
}

void write_index(const std::string& path, const Index& index) {
    write_file_atomic(path, encode_index(index));
}

Index read_index(const std::string& path) {
    return decode_index(path, read_file(path));
}

}  // namespace kinedex
