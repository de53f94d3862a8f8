#include <cmath>
#include <numbers>

#include "core/bvh.hpp"
#include "core/error.hpp"
#include "core/file_text.hpp"
#include "core/huge_pages.hpp"
#include "core/text.hpp"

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

}  // namespace

Motion parse_bvh(const std::string& path, std::string_view text) {
    Motion m;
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
    if (frames < 0 || frames != static_cast<long>(frames)) s.fail("bad frame count");
    if (lower(s.expect("Frame Time:")) != "frame") s.fail("expected 'Frame Time:'");
    std::string t = lower(s.expect("Time:"));
    double frame_time;
    if (t == "time:")
        frame_time = s.number("frame time");
    else if (t.rfind("time:", 0) == 0 && parse_number(std::string_view(t).substr(5), frame_time)) {
    } else
        s.fail("expected 'Frame Time:'");
    if (!(frame_time > 0)) s.fail("frame time must be positive");
    // Frame times are written rounded (0.0083333 for 120 Hz): snap to a whole rate when close.
    m.fps = 1.0 / frame_time;
    if (std::abs(m.fps - std::round(m.fps)) < 0.01) m.fps = std::round(m.fps);
    const std::size_t header_lines = s.line();

    // Motion data: one frame per line.
    const int nc = channel;
    const long declared = static_cast<long>(frames);
    // From the rest of the Frame Time line on.
    const std::string_view rest = text.substr(s.rest_of_line_offset());
    LineReader lines(rest);
    std::string_view line;
    m.channels.reserve(static_cast<std::size_t>(std::min<long>(declared, 10'000'000)) * nc);
    advise_huge_pages(m.channels.data(), m.channels.capacity() * sizeof(float));
    std::vector<char> is_rotation(nc, 0);
    for (const auto& n : m.skeleton.nodes)
        for (const auto& r : n.rotation) is_rotation[r.channel] = 1;
    const float to_rad = static_cast<float>(std::numbers::pi / 180.0);
    std::size_t line_no = header_lines;
    // Frame lines of exactly nc plain numbers are read in one pass over the text, without
    // splitting it into lines first (two memchr calls a line were a fifth of parsing a
    // 90 MB file); at anything else (a blank line, a bad or missing value, a frame too many)
    // the line reader takes the line and says what is wrong with it.
    const char* const rest_end = rest.data() + rest.size();
    auto read_plain_frames = [&] {
        const char* p = rest.data() + lines.offset();
        std::size_t read = 0;
        while (m.frames < declared && p < rest_end) {
            const std::size_t base = m.channels.size();
            m.channels.resize(base + nc);
            float* row = m.channels.data() + base;
            const char* q = p;
            int c = 0;
            for (; c < nc; ++c) {
                while (q < rest_end && is_space(*q)) ++q;
                double x;
                const char* after = q < rest_end ? scan_number_in_line(q, rest_end, x) : nullptr;
                if (!after) break;
                row[c] = static_cast<float>(is_rotation[c] ? x * to_rad : x);
                q = after;
            }
            while (q < rest_end && is_space(*q)) ++q;
            // The line's end as the line reader sees it: LF, CR LF, a lone CR, or the text's end.
            bool ended = c == nc;
            if (ended && q < rest_end) {
                if (*q == '\r') {
                    ++q;
                    if (q < rest_end && *q == '\n') ++q;
                } else if (*q == '\n') {
                    ++q;
                } else {
                    ended = false;
                }
            }
            if (!ended) {
                m.channels.resize(base);
                break;
            }
            p = q;
            ++m.frames;
            ++read;
        }
        if (read > 0) {
            line_no += read;
            lines.seek(static_cast<std::size_t>(p - rest.data()), lines.line_no() + read);
        }
    };
    bool first = true;
    while (true) {
        if (!first) read_plain_frames();
        if (!lines.next(line)) break;
        // The first "line" is the remainder of the Frame Time line.
        if (!first) ++line_no;
        if (first && trim(line).empty()) {
            first = false;
            continue;
        }
        first = false;
        int c = 0;
        if (trim(line).empty()) continue;
        if (m.frames >= declared)
            fail_at_line(path, line_no, "more frame lines than 'Frames: " + std::to_string(declared) + "'");
        std::size_t base = m.channels.size();
        m.channels.resize(base + nc);
        std::string_view bad;
        const bool numbers = for_each_number(
            line,
            [&](double x) {
                if (c >= nc) fail_at_line(path, line_no, "frame has more than " + std::to_string(nc) + " values");
                m.channels[base + c] = static_cast<float>(is_rotation[c] ? x * to_rad : x);
                ++c;
            },
            bad);
        if (!numbers) fail_at_line(path, line_no, "bad number '" + std::string(bad) + "'");
        if (c != nc)
            fail_at_line(path, line_no, "frame has " + std::to_string(c) + " values, expected " + std::to_string(nc));
        ++m.frames;
    }
    if (m.frames != declared)
        fail_at_line(path, line_no,
                     "'Frames: " + std::to_string(declared) + "' but " + std::to_string(m.frames) + " frame lines");
    if (m.frames == 0) fail_in_file(path, "no frames");
    return m;
}

Motion read_bvh(const std::string& path) {
    const FileText file(path);
    return parse_bvh(path, file.text());
}

}  // namespace kinedex
