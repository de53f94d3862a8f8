#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "kinedex/core/offline/bvh.hpp"
#include "kinedex/core/offline/detail/huge_pages.hpp"
#include "kinedex/core/offline/detail/number_scan.hpp"
#include "kinedex/core/offline/error.hpp"
#include "kinedex/core/offline/file_text.hpp"
#include "kinedex/core/offline/text.hpp"

namespace kinedex {
namespace {

// Hierarchy tokens: whitespace separated, with '{' and '}' always tokens of their own.
class HierarchyScanner {
public:
    HierarchyScanner(const std::string& path, std::string_view text) : path_(path), text_(text) {}

    bool next(std::string_view& tok) {
        skip_space();
        if (pos_ >= text_.size()) return false;
        std::size_t start = pos_;
        if (text_[pos_] == '{' || text_[pos_] == '}') {
            ++pos_;
        } else {
            while (pos_ < text_.size() && !is_break(text_[pos_]) && text_[pos_] != '{' && text_[pos_] != '}') ++pos_;
        }
        tok = text_.substr(start, pos_ - start);
        return true;
    }
    std::string_view expect(const char* what) {
        std::string_view tok;
        if (!next(tok)) fail(std::string("file ends, expected ") + what);
        return tok;
    }
    double number(const char* what) {
        std::string_view tok = expect(what);
        double v;
        if (!parse_number(tok, v)) fail("bad number '" + std::string(tok) + "' for " + what);
        return v;
    }
    [[noreturn]] void fail(const std::string& msg) const { fail_at_line(path_, line_, msg); }
    std::size_t line() const { return line_; }
    // Moves to the start of the next line; returns its offset.
    std::size_t rest_of_line_offset() {
        while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
        return pos_;
    }

private:
    static bool is_break(char c) { return is_space(c) || c == '\n' || c == '\r'; }
    void skip_space() {
        while (pos_ < text_.size() && is_break(text_[pos_])) {
            if (text_[pos_] == '\n')
                ++line_;
            else if (text_[pos_] == '\r') {
                if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
                ++line_;
            }
            ++pos_;
        }
    }
    const std::string& path_;
    std::string_view text_;
    std::size_t pos_ = 0;
    std::size_t line_ = 1;
};

void parse_channels(HierarchyScanner& s, SkeletonNode& node, int& channel) {
    double count = s.number("channel count");
    if (count < 0 || count > 16 || count != static_cast<int>(count)) s.fail("bad channel count");
    node.first_channel = channel;
    node.channel_count = static_cast<int>(count);
    for (int i = 0; i < node.channel_count; ++i) {
        std::string c = lower(s.expect("channel name"));
        if (c.size() != 9 || c[0] < 'x' || c[0] > 'z') s.fail("unknown channel '" + c + "'");
        int axis = c[0] - 'x';
        std::string kind = c.substr(1);
        if (kind == "position")
            node.translation[axis] = channel;
        else if (kind == "rotation")
            node.rotation.push_back({static_cast<Axis>(axis), channel});
        else
            s.fail("unknown channel '" + c + "'");
        ++channel;
    }
}

void parse_joint(HierarchyScanner& s, Skeleton& sk, int parent, std::string name, int& channel, int depth) {
    if (depth > 256) s.fail("hierarchy nested too deeply");
    if (s.expect("'{'") != "{") s.fail("expected '{' after joint '" + name + "'");
    SkeletonNode node;
    node.name = std::move(name);
    node.parent = parent;
    const int index = static_cast<int>(sk.nodes.size());
    sk.nodes.push_back(node);
    bool have_offset = false;
    while (true) {
        std::string_view tok = s.expect("'}'");
        std::string key = lower(tok);
        if (key == "}") break;
        if (key == "offset") {
            Eigen::Vector3d o;
            for (int i = 0; i < 3; ++i) o[i] = s.number("OFFSET");
            sk.nodes[index].offset = o;
            have_offset = true;
        } else if (key == "channels") {
            if (sk.nodes[index].channel_count > 0) s.fail("second CHANNELS in joint '" + sk.nodes[index].name + "'");
            parse_channels(s, sk.nodes[index], channel);
        } else if (key == "joint") {
            std::string child(s.expect("joint name"));
            parse_joint(s, sk, index, child, channel, depth + 1);
        } else if (key == "end") {
            if (lower(s.expect("'Site'")) != "site") s.fail("expected 'Site' after 'End'");
            if (s.expect("'{'") != "{") s.fail("expected '{' after End Site");
            SkeletonNode end;
            end.name = sk.nodes[index].name + "_end";
            end.parent = index;
            end.end_site = true;
            while (true) {
                std::string k = lower(s.expect("'}'"));
                if (k == "}") break;
                if (k != "offset") s.fail("unexpected '" + k + "' in End Site");
                for (int i = 0; i < 3; ++i) end.offset[i] = s.number("OFFSET");
            }
            sk.nodes.push_back(end);
        } else {
            s.fail("unexpected '" + std::string(tok) + "' in joint '" + sk.nodes[index].name + "'");
        }
    }
    if (!have_offset) s.fail("joint '" + sk.nodes[index].name + "' has no OFFSET");
}

// Everything before the frame lines.
struct BvhHeader {
    Motion motion;  // skeleton, rate and path; no frames yet
    long declared = 0;
    std::size_t header_lines = 0;   // the Frame Time line's number
    std::size_t rest = 0;           // offset of the rest of the Frame Time line
    std::vector<char> is_rotation;  // per channel: degrees, read as radians
};

BvhHeader parse_header(const std::string& path, std::string_view text) {
    BvhHeader h;
    Motion& m = h.motion;
    m.path = path;
    HierarchyScanner s(path, text);
    std::string_view tok;
    if (!s.next(tok) || lower(tok) != "hierarchy") s.fail("not a BVH file: expected HIERARCHY");
    if (lower(s.expect("ROOT")) != "root") s.fail("expected ROOT");
    int channel = 0;
    parse_joint(s, m.skeleton, -1, std::string(s.expect("root name")), channel, 0);
    m.skeleton.channel_count = channel;
    std::string k = lower(s.expect("MOTION"));
    if (k == "root") s.fail("several ROOT skeletons in one file are not supported");
    if (k != "motion") s.fail("expected MOTION, found '" + k + "'");
    // "Frames:" may be written "Frames:" "N" or "Frames:N"; "Frame Time:" likewise.
    std::string f = lower(s.expect("Frames:"));
    double frames;
    if (f == "frames:" || f == "frames") {
        std::string_view n = s.expect("frame count");
        if (n == ":") n = s.expect("frame count");
        if (!parse_number(n, frames)) s.fail("bad frame count '" + std::string(n) + "'");
    } else if (f.rfind("frames:", 0) == 0) {
        if (!parse_number(std::string_view(f).substr(7), frames)) s.fail("bad frame count");
    } else {
        s.fail("expected 'Frames:'");
    }
    // Checked before any cast (a double past a long's range converts to nothing defined).
    if (!(frames >= 0 && frames <= 2147483647.0) || frames != std::floor(frames)) s.fail("bad frame count");
    if (lower(s.expect("Frame Time:")) != "frame") s.fail("expected 'Frame Time:'");
    std::string t = lower(s.expect("Time:"));
    double frame_time;
    if (t == "time:")
        frame_time = s.number("frame time");
    else if (t.rfind("time:", 0) == 0 && parse_number(std::string_view(t).substr(5), frame_time)) {
    } else
        s.fail("expected 'Frame Time:'");
    if (!(frame_time > 0)) s.fail("frame time must be positive");
    if (!(frame_time >= 1e-5 && frame_time <= 1000))
        s.fail("frame time out of range (from 0.00001 to 1000 seconds, a rate of 100 kHz to one frame in 1000 s)");
    // Frame times are written rounded (0.0083333 for 120 Hz): snap to a whole rate when close.
    m.fps = 1.0 / frame_time;
    if (std::abs(m.fps - std::round(m.fps)) < 0.01) m.fps = std::round(m.fps);
    h.header_lines = s.line();
    m.first_frame_line = h.header_lines + 1;
    h.declared = static_cast<long>(frames);
    h.rest = s.rest_of_line_offset();
    h.is_rotation.assign(channel, 0);
    for (const auto& n : m.skeleton.nodes)
        for (const auto& r : n.rotation) h.is_rotation[r.channel] = 1;
    return h;
}

const float kDegreesToRadians = static_cast<float>(std::numbers::pi / 180.0);

// One frame line of exactly `row`'s size in plain numbers, ended by LF, CR LF, a lone CR
// or the text's end: stored in `row` and true, with p moved to the next line. False at
// anything else (p unchanged, `row` partly written), which the line reader then takes.
bool read_plain_frame(const char*& p, const char* end, std::span<const char> is_rotation, float* row) {
    const char* q = p;
    for (std::size_t c = 0; c < is_rotation.size(); ++c) {
        while (q < end && is_space(*q)) ++q;
        double x;
        const char* after = q < end ? scan_number_in_line(q, end, x) : nullptr;
        if (!after) return false;
        row[c] = static_cast<float>(is_rotation[c] ? x * kDegreesToRadians : x);
        q = after;
    }
    while (q < end && is_space(*q)) ++q;
    if (q < end) {
        if (*q == '\r') {
            ++q;
            if (q < end && *q == '\n') ++q;
        } else if (*q == '\n') {
            ++q;
        } else {
            return false;
        }
    }
    p = q;
    return true;
}

// The frame lines in one pass, every error reported at its line: the reading's state in
// one place. Frame lines of exactly nc plain numbers are read in one pass over the text,
// without splitting it into lines first (read_plain_frames); at anything else (a blank
// line, a bad or missing value, a frame too many) the line reader takes the line and says
// what is wrong with it.
class FrameLinesReader {
public:
    FrameLinesReader(const std::string& path, std::string_view text, BvhHeader h)
        : path_(path),
          m_(std::move(h.motion)),
          nc_(m_.skeleton.channel_count),
          declared_(h.declared),
          rest_(text.substr(h.rest)),
          lines_(rest_),
          is_rotation_(std::move(h.is_rotation)),
          line_no_(h.header_lines) {
        // Reserved from what the text can hold (a value takes two bytes at least), not from
        // what the header claims.
        const std::size_t can_hold = nc_ > 0 ? rest_.size() / (2 * static_cast<std::size_t>(nc_)) + 1 : 1;
        m_.channels.reserve(std::min(static_cast<std::size_t>(declared_), can_hold) * static_cast<std::size_t>(nc_));
        advise_huge_pages(m_.channels.data(), m_.channels.capacity() * sizeof(float));
    }

    Motion read() {
        std::string_view line;
        // The first "line" is the remainder of the Frame Time line.
        if (lines_.next(line) && !trim(line).empty()) frame_line(line);
        while (true) {
            read_plain_frames();
            if (!lines_.next(line)) break;
            ++line_no_;
            if (!trim(line).empty()) frame_line(line);
        }
        if (m_.frames != declared_)
            fail_at_line(
                path_, line_no_,
                "'Frames: " + std::to_string(declared_) + "' but " + std::to_string(m_.frames) + " frame lines");
        if (m_.frames == 0) fail_in_file(path_, "no frames");
        return std::move(m_);
    }

private:
    // From the line reader's position on, as many plain frame lines as there are; then
    // moves the line reader past them (the position and line count it would have reached).
    void read_plain_frames() {
        const char* const rest_end = rest_.data() + rest_.size();
        const char* p = rest_.data() + lines_.offset();
        std::size_t read = 0;
        while (m_.frames < declared_ && p < rest_end) {
            const std::size_t base = m_.channels.size();
            m_.channels.resize(base + nc_);
            if (!read_plain_frame(p, rest_end, is_rotation_, m_.channels.data() + base)) {
                m_.channels.resize(base);
                break;
            }
            ++m_.frames;
            ++read;
        }
        if (read == 0) return;
        line_no_ += read;
        lines_.seek(static_cast<std::size_t>(p - rest_.data()), lines_.line_no() + read);
    }

    // One frame line the fast path declined: read, or refused with its line.
    void frame_line(std::string_view line) {
        if (m_.frames >= declared_)
            fail_at_line(path_, line_no_, "more frame lines than 'Frames: " + std::to_string(declared_) + "'");
        const std::size_t base = m_.channels.size();
        m_.channels.resize(base + nc_);
        int c = 0;
        std::string_view bad;
        const bool numbers = for_each_number(
            line,
            [&](double x) {
                if (c >= nc_) fail_at_line(path_, line_no_, "frame has more than " + std::to_string(nc_) + " values");
                m_.channels[base + c] = static_cast<float>(is_rotation_[c] ? x * kDegreesToRadians : x);
                ++c;
            },
            bad);
        if (!numbers) fail_at_line(path_, line_no_, "bad number '" + std::string(bad) + "'");
        if (c != nc_)
            fail_at_line(path_, line_no_,
                         "frame has " + std::to_string(c) + " values, expected " + std::to_string(nc_));
        ++m_.frames;
    }

    const std::string& path_;
    Motion m_;
    const int nc_;
    const long declared_;
    const std::string_view rest_;  // from the rest of the Frame Time line on
    LineReader lines_;
    const std::vector<char> is_rotation_;
    std::size_t line_no_;  // of the line last read
};

Motion read_frames(const std::string& path, std::string_view text, BvhHeader h) {
    return FrameLinesReader(path, text, std::move(h)).read();
}

// The number of LFs in `text`, sixteen bytes at a time where SSE2 is there.
std::size_t count_line_feeds(std::string_view text) {
    std::size_t n = 0, i = 0;
#if defined(__SSE2__)
    const __m128i lf = _mm_set1_epi8('\n');
    for (; i + 16 <= text.size(); i += 16) {
        const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(text.data() + i));
        n += static_cast<std::size_t>(
            std::popcount(static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, lf)))));
    }
#endif
    for (; i < text.size(); ++i) n += text[i] == '\n';
    return n;
}

// The frame lines in two pieces at once, cut at an LF past the middle, each written
// straight into its place in one channel buffer (left uninitialized, so that each piece's
// pages are first touched by its own thread): the second piece starts at the frame after
// the first piece's LFs, which it counts before it reads. The first piece takes only
// lines that end in LF, so it writes exactly that many frames and the two never meet.
// Only files of plain frame lines take this path (the common case, and the one worth
// splitting): anything else, a blank line, a lone CR in the first piece, a bad value, a
// count that does not add up, returns nothing, and the one-pass reader reads the file
// again and says why.
std::optional<Motion> read_frames_in_two_pieces(std::string_view text, const BvhHeader& h, const RunJobs& run_jobs) {
    const auto nc = static_cast<std::size_t>(h.motion.skeleton.channel_count);
    // The frame lines start on the line after Frame Time, which must hold nothing else.
    std::string_view rest = text.substr(h.rest);
    if (rest.empty() || nc == 0 || h.declared < 2) return std::nullopt;
    rest.remove_prefix(rest[0] == '\r' && rest.size() > 1 && rest[1] == '\n' ? 2 : 1);
    // A value takes at least two bytes: a count beyond that is wrong, and not reserved for.
    const auto declared = static_cast<std::size_t>(h.declared);
    if (declared * nc * 2 > rest.size() + 1 || declared > static_cast<std::size_t>(INT_MAX)) return std::nullopt;
    // The first piece a little longer than half: the second job first counts its LFs,
    // which takes about an eighth of the time reading them does.
    const std::size_t lf = rest.find('\n', rest.size() / 15 * 8);
    if (lf == std::string_view::npos || lf + 1 >= rest.size()) return std::nullopt;
    const std::string_view pieces[2] = {rest.substr(0, lf + 1), rest.substr(lf + 1)};

    Motion m = h.motion;
    m.channels.reserve(declared * nc);
    advise_huge_pages(m.channels.data(), m.channels.capacity() * sizeof(float));
    m.channels.resize(declared * nc);  // uninitialized: written by the pieces below
    struct Piece {
        std::size_t first = 0, frames = 0;  // frames from `first` on
        bool whole = false;                 // every line read, as plain frames
    } done[2];
    auto read_piece = [&](int k) {
        Piece& d = done[k];
        if (k == 1) d.first = count_line_feeds(pieces[0]);
        if (d.first > declared) return;
        const char *p = pieces[k].data(), *const end = p + pieces[k].size();
        while (p < end && d.first + d.frames < declared &&
               read_plain_frame(p, end, h.is_rotation, m.channels.data() + (d.first + d.frames) * nc)) {
            ++d.frames;
            if (k == 0 && p[-1] != '\n') return;  // a lone CR: the LF count is not the frame count
        }
        // Blanks and line ends may close the file.
        if (k == 1)
            while (p < end && (is_space(*p) || is_line_end(*p))) ++p;
        d.whole = p == end;
    };
    const std::function<void()> jobs[2] = {[&] { read_piece(0); }, [&] { read_piece(1); }};
    run_jobs(jobs);
    if (!done[0].whole || !done[1].whole || done[0].frames != done[1].first ||
        done[1].first + done[1].frames != declared)
        return std::nullopt;
    m.frames = static_cast<int>(declared);
    return m;
}

}  // namespace

std::optional<Motion> parse_bvh_in_two_pieces(const std::string& path, std::string_view text_with_bom,
                                              const RunJobs& run_jobs) {
    const std::string_view text = without_bom(text_with_bom);
    return read_frames_in_two_pieces(text, parse_header(path, text), run_jobs);
}

Motion parse_bvh(const std::string& path, std::string_view text_with_bom, const RunJobs& run_jobs) {
    const std::string_view text = without_bom(text_with_bom);
    BvhHeader h = parse_header(path, text);
    // A thread costs tens of microseconds to start, a megabyte about a millisecond to read.
    constexpr std::size_t kSplitFrom = 1u << 20;
    if (run_jobs && text.size() - h.rest >= kSplitFrom)
        if (auto m = read_frames_in_two_pieces(text, h, run_jobs)) return std::move(*m);
    return read_frames(path, text, std::move(h));
}

Motion read_bvh(const std::string& path, const RunJobs& run_jobs) {
    const FileText file(path);
    return file.parse([&] { return parse_bvh(path, file.text(), run_jobs); });
}

}  // namespace kinedex
