// AMC: a header (':FULLY-SPECIFIED', ':DEGREES' or ':RADIANS', comments), then frames:
// a line with the frame number, then one line per bone: name and its dof values.
#include <cstring>
#include <filesystem>
#include <numbers>
#include <unordered_map>

#include "kinedex/core/offline/asf_amc.hpp"
#include "kinedex/core/offline/detail/number_scan.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/file_text.hpp"
#include "kinedex/core/offline/text.hpp"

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

// The reading of one AMC text: its state in one place. The general path goes line by
// line (header lines, frame numbers, bone lines, each error with its line); from the
// second frame on, the fast path (RepeatedFrames) takes over for as long as the frames
// repeat the first one's form, and hands the position back to the line reader.
class AmcReader {
public:
    static constexpr long kMaxFrameNumber = 1L << 40;
    AmcReader(const std::string& path, std::string_view text, const Skeleton& skeleton, double fps)
        : path_(path),
          text_(text),
          sk_(skeleton),
          nc_(skeleton.channel_count),
          lines_(text),
          seen_(skeleton.nodes.size(), 0),
          repeated_(skeleton, order_, factor_) {
        m_.path = path;
        m_.skeleton = skeleton;
        m_.fps = fps;
        for (std::size_t i = 0; i < skeleton.nodes.size(); ++i)
            node_of_.emplace(skeleton.nodes[i].name, static_cast<int>(i));
        m_.channels.reserve(text.size() / 4);
    }

    Motion read() {
        std::string_view line;
        while (lines_.next(line)) {
            line = trim(line);
            if (line.empty() || line.front() == '#') continue;
            long n;
            if (line.front() == ':')
                header_line(line);
            else if (parse_int(line, n))  // a line of digits alone starts a frame
                start_frame(n);
            else
                bone_line(line);
        }
        close_frame();
        if (m_.frames == 0) fail_in_file(path_, "no frames");
        return std::move(m_);
    }

private:
    void header_line(std::string_view line) {
        const std::string k = lower(line);
        if (k.rfind(":degrees", 0) == 0)
            degrees_ = true;
        else if (k.rfind(":radians", 0) == 0)
            degrees_ = false;
    }

    // Units: translations to the skeleton's length units, rotations to radians; the unit
    // is known from the header, before the first frame.
    void set_units() {
        factor_.assign(nc_, degrees_ ? std::numbers::pi / 180.0 : 1.0);
        for (const auto& nd : sk_.nodes)
            for (int c : nd.translation)
                if (c >= 0) factor_[c] = sk_.length_scale;
    }

    void start_frame(long n) {
        close_frame();
        // Frame numbers count frames: far below a long's end, so that counting on from one
        // cannot overflow.
        if (n > kMaxFrameNumber)
            fail_at_line(path_, lines_.line_no(), "frame number " + std::to_string(n) + " out of range");
        if (!in_frame_) {
            expected_ = n;  // files count from 1 (CMU, HDM05) or 0
            set_units();
        }
        if (n != expected_)
            fail_at_line(path_, lines_.line_no(),
                         "frame number " + std::to_string(n) + ", expected " + std::to_string(expected_));
        ++expected_;
        in_frame_ = true;
        frame_line_ = lines_.line_no();
        append_row();
        std::fill(seen_.begin(), seen_.end(), 0);
        seen_count_ = 0;
        order_pos_ = 0;
        if (first_frame_bones_ == static_cast<int>(order_.size()) && !order_.empty()) read_repeated_frames();
    }

    void append_row() {
        m_.channels.resize(m_.channels.size() + nc_, 0.0f);
        row_ = m_.channels.data() + m_.channels.size() - nc_;
        ++m_.frames;
    }

    void close_frame() {
        if (!in_frame_) return;
        if (first_frame_bones_ < 0)
            first_frame_bones_ = seen_count_;
        else if (seen_count_ != first_frame_bones_) {
            // Name what is missing (a file cut in the middle of its last frame, most often).
            std::string missing;
            int named = 0;
            for (int b : order_)
                if (!seen_[static_cast<std::size_t>(b)] && named++ < 3)
                    missing += (missing.empty() ? "" : ", ") + sk_.nodes[static_cast<std::size_t>(b)].name;
            fail_at_line(path_, frame_line_,
                         "frame " + std::to_string(expected_ - 1) + " has only " + std::to_string(seen_count_) +
                             " of the first frame's " + std::to_string(first_frame_bones_) + " bones (missing " +
                             missing + (named > 3 ? ", ..." : "") + ")");
        }
    }

    void bone_line(std::string_view line) {
        if (!in_frame_) fail_at_line(path_, lines_.line_no(), "bone values before the first frame number");
        Tokens t(line);
        std::string_view name;
        t.next(name);
        const int index = bone_index(name);
        if (m_.frames == 1) order_.push_back(index);
        ++order_pos_;
        const SkeletonNode& node = sk_.nodes[index];
        if (seen_[index]) fail_at_line(path_, lines_.line_no(), "bone '" + std::string(name) + "' twice in one frame");
        seen_[index] = 1;
        ++seen_count_;
        int k = 0;
        std::string_view bad;
        const bool numbers = for_each_number(
            t.rest(),
            [&](double v) {
                if (k >= node.channel_count)
                    fail_at_line(path_, lines_.line_no(),
                                 "bone '" + std::string(name) + "' has " + std::to_string(node.channel_count) +
                                     " dofs, more values given");
                row_[node.first_channel + k] = static_cast<float>(v * factor_[node.first_channel + k]);
                ++k;
            },
            bad);
        if (!numbers) fail_at_line(path_, lines_.line_no(), "bad number '" + std::string(bad) + "'");
        if (k != node.channel_count)
            fail_at_line(path_, lines_.line_no(),
                         "bone '" + std::string(name) + "' needs " + std::to_string(node.channel_count) +
                             " values, found " + std::to_string(k));
    }

    // Frames list their bones in the same order: the bone that came next last time is
    // tried before the hash lookup.
    int bone_index(std::string_view name) const {
        if (order_pos_ < order_.size() && sk_.nodes[order_[order_pos_]].name == name) return order_[order_pos_];
        auto it = node_of_.find(name);
        if (it == node_of_.end())
            fail_at_line(path_, lines_.line_no(), "unknown bone '" + std::string(name) + "' (not in the skeleton)");
        return it->second;
    }

    // At the bone lines of a frame just begun: reads it and the frames after it for as
    // long as they repeat the first frame's form, then moves the line reader past them
    // (the position and line count it would have reached).
    void read_repeated_frames() {
        if (repeated_.prepared() != order_.size()) repeated_.prepare();
        const char* const begin = text_.data();
        const char* const end = begin + text_.size();
        const char* p = begin + lines_.offset();
        std::size_t line_no = lines_.line_no();
        while (true) {
            const char* after = repeated_.bones(p, end, row_);
            if (!after) {  // the general path reads this frame afresh: none of its bones seen yet
                std::fill(row_, row_ + nc_, 0.0f);
                std::fill(seen_.begin(), seen_.end(), 0);
                seen_count_ = 0;
                order_pos_ = 0;
                break;
            }
            p = after;
            line_no += order_.size();
            seen_count_ = first_frame_bones_;
            long n;
            const char* next = RepeatedFrames::frame_number(p, end, n);
            if (!next || n != expected_) {  // this frame is complete; the next line is the reader's
                for (int b : order_) seen_[b] = 1;
                order_pos_ = order_.size();
                break;
            }
            p = next;
            ++line_no;
            ++expected_;
            frame_line_ = line_no;
            append_row();
        }
        lines_.seek(static_cast<std::size_t>(p - begin), line_no);
    }

    const std::string& path_;
    std::string_view text_;
    const Skeleton& sk_;
    const int nc_;
    Motion m_;
    LineReader lines_;
    std::unordered_map<std::string_view, int> node_of_;
    bool degrees_ = true;
    std::vector<int> order_;  // bone order of the first frame
    std::size_t order_pos_ = 0;
    std::vector<double> factor_;
    bool in_frame_ = false;
    long expected_ = 0;  // the next frame's number
    std::vector<char> seen_;
    int seen_count_ = 0, first_frame_bones_ = -1;
    float* row_ = nullptr;  // the current frame's values
    std::size_t frame_line_ = 0;
    RepeatedFrames repeated_;
};

}  // namespace

Motion parse_amc(const std::string& path, std::string_view text, const Skeleton& skeleton, double fps) {
    return AmcReader(path, without_bom(text), skeleton, fps).read();
}

Motion read_amc(const std::string& path, const Skeleton& skeleton, double fps) {
    const FileText file(path);
    return file.parse([&] { return parse_amc(path, file.text(), skeleton, fps); });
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
