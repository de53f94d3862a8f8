// AMC: a header (':FULLY-SPECIFIED', ':DEGREES' or ':RADIANS', comments), then frames:
// a line with the frame number, then one line per bone: name and its dof values.
#include <cstring>
#include <filesystem>
#include <numbers>
#include <unordered_map>

#include "core/offline/asf_amc.hpp"
#include "core/offline/error.hpp"
#include "core/offline/file_text.hpp"
#include "core/offline/text.hpp"

namespace kinedex {

namespace {

// Frames after the first repeat its bones in its order, so they are read in one pass over
// the text: no line splitting, trimming, name lookup or per-line bookkeeping, which were
// most of an AMC frame's parse time. Anything else (a comment, a blank line, another
// order, leading blanks, any error) stops it at the start of the frame concerned, and the
// general line-by-line path reads that frame, reporting errors with their line.
class RepeatedFrames {
public:
    RepeatedFrames(const Skeleton& sk, const std::vector<int>& order, const std::vector<double>& factor)
        : sk_(sk), order_(order), factor_(factor) {}
    // Names as two masked words, compared in two loads (a memcmp call per line was a
    // twentieth of a parse); built once the first frame has fixed the order.
    void prepare() {
        names_.clear();
        for (int index : order_) {
            const std::string& name = sk_.nodes[index].name;
            Name n{};
            n.length = name.size();
            for (std::size_t i = 0; i < name.size() && i < 16; ++i) {
                n.word[i / 8] |= static_cast<std::uint64_t>(static_cast<unsigned char>(name[i])) << (8 * (i % 8));
                n.mask[i / 8] |= std::uint64_t{0xFF} << (8 * (i % 8));
            }
            names_.push_back(n);
        }
    }
    std::size_t prepared() const { return names_.size(); }
    // The bone lines of one frame at p, into row; the end, or nullptr where they depart.
    const char* bones(const char* p, const char* end, float* row) const {
        for (std::size_t b = 0; b < order_.size(); ++b) {
            const SkeletonNode& node = sk_.nodes[order_[b]];
            const std::size_t len = names_[b].length;
            if (static_cast<std::size_t>(end - p) <= len || !is_space(p[len]) || !same_name(p, end, b)) return nullptr;
            p += len;
            for (int k = 0; k < node.channel_count; ++k) {
                while (p < end && is_space(*p)) ++p;
                double v;
                p = scan_number_in_line(p, end, v);
                if (!p) return nullptr;
                const int c = node.first_channel + k;
                row[c] = static_cast<float>(v * factor_[c]);
            }
            p = line_end(p, end);
            if (!p) return nullptr;
        }
        return p;
    }
    // A frame-number line (digits alone) at p: the end, or nullptr.
    static const char* frame_number(const char* p, const char* end, long& n) {
        const char* q = p;
        n = 0;
        while (q < end && *q >= '0' && *q <= '9' && q - p < 12) n = n * 10 + (*q++ - '0');
        return q == p ? nullptr : line_end(q, end);
    }

private:
    struct Name {
        std::uint64_t word[2], mask[2];
        std::size_t length;
    };
    // The name of the b-th bone at p (at least its length + 1 bytes are there).
    bool same_name(const char* p, const char* end, std::size_t b) const {
        const Name& n = names_[b];
        if (n.length > 16 || end - p < 16) return std::memcmp(p, sk_.nodes[order_[b]].name.data(), n.length) == 0;
        std::uint64_t w[2];
        std::memcpy(w, p, sizeof w);
        return (((w[0] ^ n.word[0]) & n.mask[0]) | ((w[1] ^ n.word[1]) & n.mask[1])) == 0;
    }
    // Blanks, then the end of the line (LF, CR LF, or the end of the text): past it, or nullptr.
    static const char* line_end(const char* p, const char* end) {
        while (p < end && is_space(*p)) ++p;
        if (p == end) return p;
        if (*p == '\n') return p + 1;
        if (*p == '\r' && p + 1 < end && p[1] == '\n') return p + 2;
        return nullptr;
    }
    const Skeleton& sk_;
    const std::vector<int>& order_;
    const std::vector<double>& factor_;
    std::vector<Name> names_;
};

}  // namespace

Motion parse_amc(const std::string& path, std::string_view text, const Skeleton& skeleton, double fps) {
    Motion m;
    m.path = path;
    m.skeleton = skeleton;
    m.fps = fps;
    const int nc = skeleton.channel_count;

    std::unordered_map<std::string_view, int> node_of;
    for (std::size_t i = 0; i < skeleton.nodes.size(); ++i)
        node_of.emplace(skeleton.nodes[i].name, static_cast<int>(i));

    LineReader lines(text);
    std::string_view line;
    bool degrees = true;
    // A line of digits alone starts a frame.
    auto frame_number = [](std::string_view l, long& n) { return parse_int(l, n); };

    std::vector<int> order;  // bone order of the first frame
    std::size_t order_pos = 0;
    // Units: translations to the skeleton's length units, rotations to radians; the unit
    // is known from the header, before the first frame.
    std::vector<double> factor;
    bool in_frame = false;
    long expected = 0;
    std::vector<char> seen(skeleton.nodes.size(), 0);
    int seen_count = 0, first_frame_bones = -1;
    float* row = nullptr;
    std::size_t frame_line = 0;
    auto close_frame = [&]() {
        if (!in_frame) return;
        if (first_frame_bones < 0)
            first_frame_bones = seen_count;
        else if (seen_count != first_frame_bones)
            fail_at_line(path, frame_line,
                         "frame " + std::to_string(expected - 1) + " has " + std::to_string(seen_count) +
                             " bones, the first frame " + std::to_string(first_frame_bones));
    };
    m.channels.reserve(text.size() / 4);
    RepeatedFrames repeated(skeleton, order, factor);
    // At the bone lines of a frame just begun: reads it and the frames after it for as long
    // as they repeat the first frame's form, then hands the rest back to the line reader.
    auto read_repeated_frames = [&] {
        if (repeated.prepared() != order.size()) repeated.prepare();
        const char* const begin = text.data();
        const char* const end = begin + text.size();
        const char* p = begin + lines.offset();
        std::size_t line_no = lines.line_no();
        while (true) {
            const char* after = repeated.bones(p, end, row);
            if (!after) {  // the general path reads this frame afresh
                std::fill(row, row + nc, 0.0f);
                break;
            }
            p = after;
            line_no += order.size();
            seen_count = first_frame_bones;
            long n;
            const char* next = RepeatedFrames::frame_number(p, end, n);
            if (!next || n != expected) {  // this frame is complete; the next line is the reader's
                for (int b : order) seen[b] = 1;
                order_pos = order.size();
                break;
            }
            p = next;
            ++line_no;
            ++expected;
            frame_line = line_no;
            m.channels.resize(m.channels.size() + nc, 0.0f);
            row = m.channels.data() + m.channels.size() - nc;
            ++m.frames;
        }
        lines.seek(static_cast<std::size_t>(p - begin), line_no);
    };
    while (lines.next(line)) {
        line = trim(line);
        if (line.empty() || line.front() == '#') continue;
        if (line.front() == ':') {
            std::string k = lower(line);
            if (k.rfind(":degrees", 0) == 0)
                degrees = true;
            else if (k.rfind(":radians", 0) == 0)
                degrees = false;
            continue;
        }
        long n;
        if (frame_number(line, n)) {
            close_frame();
            if (!in_frame) {
                expected = n;  // files count from 1 (CMU, HDM05) or 0
                factor.assign(nc, degrees ? std::numbers::pi / 180.0 : 1.0);
                for (const auto& nd : skeleton.nodes)
                    for (int c : nd.translation)
                        if (c >= 0) factor[c] = skeleton.length_scale;
            }
            if (n != expected)
                fail_at_line(path, lines.line_no(),
                             "frame number " + std::to_string(n) + ", expected " + std::to_string(expected));
            ++expected;
            in_frame = true;
            frame_line = lines.line_no();
            m.channels.resize(m.channels.size() + nc, 0.0f);
            row = m.channels.data() + m.channels.size() - nc;
            std::fill(seen.begin(), seen.end(), 0);
            seen_count = 0;
            order_pos = 0;
            ++m.frames;
            if (first_frame_bones == static_cast<int>(order.size()) && !order.empty()) read_repeated_frames();
            continue;
        }
        if (!in_frame) fail_at_line(path, lines.line_no(), "bone values before the first frame number");
        Tokens t(line);
        std::string_view name;
        t.next(name);
        // Frames list their bones in the same order: try the bone that came next last time
        // before the hash lookup.
        int index;
        if (order_pos < order.size() && skeleton.nodes[order[order_pos]].name == name) {
            index = order[order_pos];
        } else {
            auto it = node_of.find(name);
            if (it == node_of.end())
                fail_at_line(path, lines.line_no(), "unknown bone '" + std::string(name) + "' (not in the skeleton)");
            index = it->second;
        }
        if (m.frames == 1) order.push_back(index);
        ++order_pos;
        const SkeletonNode& node = skeleton.nodes[index];
        if (seen[index]) fail_at_line(path, lines.line_no(), "bone '" + std::string(name) + "' twice in one frame");
        seen[index] = 1;
        ++seen_count;
        int k = 0;
        std::string_view bad;
        const bool numbers = for_each_number(
            t.rest(),
            [&](double v) {
                if (k >= node.channel_count)
                    fail_at_line(path, lines.line_no(),
                                 "bone '" + std::string(name) + "' has " + std::to_string(node.channel_count) +
                                     " dofs, more values given");
                row[node.first_channel + k] = static_cast<float>(v * factor[node.first_channel + k]);
                ++k;
            },
            bad);
        if (!numbers) fail_at_line(path, lines.line_no(), "bad number '" + std::string(bad) + "'");
        if (k != node.channel_count)
            fail_at_line(path, lines.line_no(),
                         "bone '" + std::string(name) + "' needs " + std::to_string(node.channel_count) +
                             " values, found " + std::to_string(k));
    }
    close_frame();
    if (m.frames == 0) fail_in_file(path, "no frames");
    return m;
}

Motion read_amc(const std::string& path, const Skeleton& skeleton, double fps) {
    const FileText file(path);
    return parse_amc(path, file.text(), skeleton, fps);
}

std::vector<std::string> asf_files_beside(const std::string& amc_path) {
    namespace fs = std::filesystem;
    fs::path amc(amc_path);
    fs::path dir = amc.parent_path().empty() ? fs::path(".") : amc.parent_path();
    std::vector<std::string> asfs;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && lower(e.path().extension().string()) == ".asf") asfs.push_back(e.path().string());
    std::sort(asfs.begin(), asfs.end());
    return asfs;
}

std::string choose_asf_for(const std::string& amc_path, const std::vector<std::string>& asfs) {
    namespace fs = std::filesystem;
    const std::string stem = fs::path(amc_path).stem().string();
    const std::string* best = nullptr;
    std::size_t best_len = 0;
    for (const auto& a : asfs) {
        std::string s = fs::path(a).stem().string();
        if (s.size() > best_len && stem.compare(0, s.size(), s) == 0) {
            best = &a;
            best_len = s.size();
        }
    }
    if (best) return *best;
    if (asfs.size() == 1) return asfs.front();
    fail_in_file(amc_path, asfs.empty() ? "no .asf skeleton in its folder (give one with --asf)"
                                        : "several .asf files in its folder and none is a prefix of its name "
                                          "(give one with --asf)");
}

std::string find_asf_for(const std::string& amc_path) {
    return choose_asf_for(amc_path, asf_files_beside(amc_path));
}

}  // namespace kinedex
