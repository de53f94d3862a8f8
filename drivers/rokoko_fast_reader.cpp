#include "kinedex/drivers/detail/rokoko_fast_reader.hpp"

#include <bit>
#include <cstring>
#include <string_view>

#include "kinedex/drivers/detail/json_chars.hpp"
#include "kinedex/drivers/detail/json_number.hpp"

namespace kinedex::drivers {
namespace {

using detail::is_json_blank;
using detail::load8;
using detail::load_word;

// The body joints read, in the order Studio writes them (Rokoko's Unity plugin,
// JsonLiveSerializerV3.cs), each with its humanoid bone: the next key is looked for here
// first, after the one before it.
struct JointKey {
    std::string_view name;
    int bone = -1;
};
const std::array<JointKey, kHumanoidBoneCount - 1> kJointsInStudiosOrder = [] {
    constexpr std::array<std::string_view, kHumanoidBoneCount - 1> order = {"hip",
                                                                            "spine",
                                                                            "chest",
                                                                            "neck",
                                                                            "head",
                                                                            "leftShoulder",
                                                                            "leftUpperArm",
                                                                            "leftLowerArm",
                                                                            "leftHand",
                                                                            "rightShoulder",
                                                                            "rightUpperArm",
                                                                            "rightLowerArm",
                                                                            "rightHand",
                                                                            "leftUpLeg",
                                                                            "leftLeg",
                                                                            "leftFoot",
                                                                            "leftToe",
                                                                            "rightUpLeg",
                                                                            "rightLeg",
                                                                            "rightFoot",
                                                                            "rightToe",
                                                                            "leftMiddleProximal",
                                                                            "rightMiddleProximal"};
    std::array<JointKey, kHumanoidBoneCount - 1> out{};
    for (std::size_t k = 0; k < order.size(); ++k) {
        out[k].name = order[k];
        for (int b = 0; b < kHumanoidBoneCount; ++b)
            if (kRokokoJointOfBone[b] != nullptr && order[k] == kRokokoJointOfBone[b]) out[k].bone = b;
    }
    return out;
}();

// Whether the key (a string inside the datagram, so its bytes are all readable) is the
// name: a few overlapping 8-byte loads for names of 8 to 24 bytes, no library call.
bool same_key(std::string_view name, std::string_view key) {
    if (name.size() != key.size()) return false;
    const std::size_t n = name.size();
    if (n < 8 || n > 24) return name == key;
    const char *a = name.data(), *b = key.data();
    const std::size_t middle = n > 16 ? 8 : n - 8;
    return load8(a) == load8(b) && load8(a + middle) == load8(b + middle) && load8(a + n - 8) == load8(b + n - 8);
}

// The magnitude below which a component is read fast: a margin below the general reader's
// bound (|x| <= kMaxPosition, on the correctly rounded double) wider than the fast path's
// approximation can be off by, so the approximation never decides a number at the bound.
constexpr double kComponentBound = static_cast<double>(RokokoLimits::kMaxPosition) - 1;

class FastReader {
public:
    FastReader(const char* begin, const char* end, RokokoFastRead& out) : p_(begin), end_(end), out_(out) {}

    bool read() {
        blanks();
        if (!at('{')) return false;
        ++p_;
        const bool fields = each_field([&](std::string_view k) {
            if (k == "version") return version();
            if (k == "fps") return fps();
            if (k == "scene") return scene();
            return skip(1);
        });
        if (!fields) return false;
        blanks();
        return p_ == end_ && has_version_ && have_actors_;
    }

private:
    // ---- JSON ----

    void blanks() {
        while (p_ < end_ && is_json_blank(*p_)) ++p_;
    }
    bool at(char c) const { return p_ < end_ && *p_ == c; }
    // A string's text after its opening quote, up to its closing one (past it after).
    bool string(std::string_view& s) {
        const char* b = p_;
        if constexpr (std::endian::native == std::endian::little) {
            // Eight bytes at a time: the first that is a quote, a backslash, a control
            // character or not ASCII (each test exact for the lowest byte it marks).
            constexpr std::uint64_t ones = 0x0101010101010101, highs = 0x8080808080808080;
            while (end_ - p_ >= 8) {
                const std::uint64_t v = load8(p_);
                const std::uint64_t quote = v ^ (ones * '"'), backslash = v ^ (ones * '\\');
                const std::uint64_t marks =
                    (((quote - ones) & ~quote) | ((backslash - ones) & ~backslash) | ((v - ones * 0x20) & ~v) | v) &
                    highs;
                if (marks == 0) {
                    p_ += 8;
                    continue;
                }
                p_ += std::countr_zero(marks) / 8;
                if (*p_ != '"') return false;
                s = {b, static_cast<std::size_t>(p_ - b)};
                ++p_;
                return true;
            }
        }
        for (;; ++p_) {
            if (p_ == end_) return false;
            const auto c = static_cast<unsigned char>(*p_);
            if (c == '"') break;
            if (c == '\\' || c < 0x20 || c >= 0x80) return false;
        }
        s = {b, static_cast<std::size_t>(p_ - b)};
        ++p_;
        return true;
    }
    // Each field of the object whose '{' was just read, on_field(key) reading its value
    // (at its first byte).
    template <typename OnField>
    bool each_field(OnField&& on_field) {
        blanks();
        if (at('}')) {
            ++p_;
            return true;
        }
        for (;;) {
            blanks();
            if (!at('"')) return false;
            ++p_;
            std::string_view k;
            if (!string(k)) return false;
            blanks();
            if (!at(':')) return false;
            ++p_;
            blanks();
            if (!on_field(k)) return false;
            blanks();
            if (p_ == end_) return false;
            const char c = *p_++;
            if (c == '}') return true;
            if (c != ',') return false;
        }
    }
    // Each element of the array whose '[' was just read, on_element() reading it.
    template <typename OnElement>
    bool each_element(OnElement&& on_element) {
        blanks();
        if (at(']')) {
            ++p_;
            return true;
        }
        for (;;) {
            blanks();
            if (!on_element()) return false;
            blanks();
            if (p_ == end_) return false;
            const char c = *p_++;
            if (c == ']') return true;
            if (c != ',') return false;
        }
    }
    bool literal(std::string_view word) {
        if (static_cast<std::size_t>(end_ - p_) < word.size() || std::memcmp(p_, word.data(), word.size()) != 0)
            return false;
        p_ += word.size();
        return true;
    }
    bool number(JsonDecimal& n, const char*& begin) {
        begin = p_;
        const char* after = scan_json_number(p_, end_, n);
        if (after == nullptr) return false;
        p_ = after;
        return true;
    }
    // A number the layout reads as a double, as the general reader converts it.
    bool double_number(double& x) {
        JsonDecimal n;
        const char* begin = nullptr;
        return number(n, begin) && json_decimal_to_double(n, begin, p_, x);
    }
    // Any value read past, inside `depth` containers.
    bool skip(int depth) {
        if (p_ == end_) return false;
        switch (*p_) {
            case '{':
                if (depth >= RokokoLimits::kMaxDepth) return false;
                ++p_;
                return each_field([&](std::string_view) { return skip(depth + 1); });
            case '[':
                if (depth >= RokokoLimits::kMaxDepth) return false;
                ++p_;
                return each_element([&] { return skip(depth + 1); });
            case '"': {
                ++p_;
                std::string_view s;
                return string(s);
            }
            case 't':
                return literal("true");
            case 'f':
                return literal("false");
            case 'n':
                return literal("null");
            default: {
                JsonDecimal n;
                const char* begin = nullptr;
                return number(n, begin) && json_decimal_is_moderate(n);
            }
        }
    }
    bool is_container() const { return at('{') || at('['); }

    // ---- the layout (as drivers/rokoko_decoder.cpp's Reader reads it) ----

    bool version() {
        double x = 0;
        if (!double_number(x)) return false;
        has_version_ = true;
        return x >= 3 && x < 5;
    }
    bool fps() {
        double x = 0;
        if (!double_number(x) || !(x >= 1 && x <= 1000)) return false;
        out_.fps = x;
        return true;
    }
    bool scene() {
        if (at('[')) return false;
        if (!at('{')) return skip(1);
        ++p_;
        return each_field([&](std::string_view k) {
            if (k == "timestamp") return double_number(out_.timestamp);
            if (k == "actors") return actors();
            return skip(2);
        });
    }
    bool actors() {
        if (at('{')) return false;
        if (!at('[')) return skip(2);
        have_actors_ = true;
        ++p_;
        return each_element([&] { return at('{') ? actor() : skip(3); });
    }
    bool actor() {
        if (out_.actors == RokokoFastRead::kMaxActors) return false;
        RokokoReadActor& a = out_.actor[static_cast<std::size_t>(out_.actors++)];
        a.pose.present.fill(false);
        a.pose.bones.fill(RokokoJointPose{});
        a.pose.name[0] = '\0';
        a.has_name = a.name_fits = false;
        hint_ = 0;
        ++p_;
        return each_field([&](std::string_view k) {
            if (k == "name") return name(a);
            if (k != "body") return skip(4);
            if (at('[')) return false;
            if (!at('{')) return skip(4);
            ++p_;
            return body(a.pose);
        });
    }
    bool name(RokokoReadActor& a) {
        if (is_container()) return false;
        a.has_name = true;
        if (!at('"')) {
            a.name_fits = false;
            return skip(4);
        }
        ++p_;
        std::string_view s;
        if (!string(s)) return false;
        a.name_fits = s.size() <= static_cast<std::size_t>(RokokoPose::kMaxNameBytes);
        if (a.name_fits) {
            std::memcpy(a.pose.name.data(), s.data(), s.size());
            a.pose.name[s.size()] = '\0';
        }
        return true;
    }
    // The humanoid bone of a body joint's key, or -1: the joint after the last one found
    // first.
    int bone_of(std::string_view k) {
        const auto n = static_cast<int>(kJointsInStudiosOrder.size());
        for (int i = 0; i < n; ++i) {
            const int at = (hint_ + i) % n;
            if (same_key(kJointsInStudiosOrder[static_cast<std::size_t>(at)].name, k)) {
                hint_ = (at + 1) % n;
                return kJointsInStudiosOrder[static_cast<std::size_t>(at)].bone;
            }
        }
        return -1;
    }
    bool body(RokokoPose& pose) {
        return each_field([&](std::string_view k) {
            const int bone = bone_of(k);
            if (bone < 0 || !at('{')) return skip(5);
            ++p_;
            return joint(pose, bone);
        });
    }
    // The text at p is `word` (one of Studio's own pieces): past it.
    // Compared in overlapping loads of 4 or 8 bytes, where a compiler may call memcmp for
    // lengths that are not a power of two.
    template <std::size_t N>
    bool piece(const char*& p, const char (&word)[N]) const {
        constexpr std::size_t n = N - 1;
        static_assert(n <= 24);
        if (static_cast<std::size_t>(end_ - p) < n) return false;
        bool same = true;
        if constexpr (n < 4) {
            for (std::size_t i = 0; i < n; ++i) same = same && p[i] == word[i];
        } else if constexpr (n < 8) {
            same = load_word<std::uint32_t>(p) == load_word<std::uint32_t>(word) &&
                   load_word<std::uint32_t>(p + n - 4) == load_word<std::uint32_t>(word + n - 4);
        } else {
            constexpr std::size_t middle = n > 16 ? 8 : n - 8;
            same = load8(p) == load8(word) && load8(p + middle) == load8(word + middle) &&
                   load8(p + n - 8) == load8(word + n - 8);
        }
        if (!same) return false;
        p += n;
        return true;
    }
    // A component's number at p (a position's or a rotation's) as a float, past it; false
    // (p not moved) where the fast path cannot show the float or the number is near the
    // bound (kComponentBound), where the general reader decides.
    bool component(const char*& p, float& f) const {
        JsonDecimal n;
        const char* after = scan_json_number(p, end_, n);
        double approx = 0;
        if (after == nullptr || !json_decimal_to_float(n, f, approx) ||
            !(approx > -kComponentBound && approx < kComponentBound))
            return false;
        p = after;
        return true;
    }
    // A joint as Studio writes it, without blanks ({"position":{"x":X,"y":Y,"z":Z},"rotation":
    // {"x":X,"y":Y,"z":Z,"w":W}}), read straight through after its '{'; false (nothing read)
    // for anything else, which joint() then reads field by field.
    [[gnu::flatten]] bool joint_as_studio_writes(RokokoJointPose& j) {
        const char* p = p_;
        std::array<float, 3> xyz{};
        std::array<float, 4> xyzw{};
        const bool read = piece(p, "\"position\":{\"x\":") && component(p, xyz[0]) && piece(p, ",\"y\":") &&
                          component(p, xyz[1]) && piece(p, ",\"z\":") && component(p, xyz[2]) &&
                          piece(p, "},\"rotation\":{\"x\":") && component(p, xyzw[0]) && piece(p, ",\"y\":") &&
                          component(p, xyzw[1]) && piece(p, ",\"z\":") && component(p, xyzw[2]) &&
                          piece(p, ",\"w\":") && component(p, xyzw[3]) && piece(p, "}}");
        std::array<float, 4> q{};
        if (!read || !rokoko_unit_rotation(xyzw, q)) return false;
        j.p = xyz;
        j.q = q;
        p_ = p;
        return true;
    }
    bool joint(RokokoPose& pose, int bone) {
        if (joint_as_studio_writes(pose.bones[bone])) {
            pose.present[bone] = true;
            return true;
        }
        std::uint8_t parts = 0;  // bit 0: its position came, bit 1: its rotation
        const bool fields = each_field([&](std::string_view k) {
            const bool position = k == "position", rotation = !position && k == "rotation";
            if (!(position || rotation) || !at('{')) return skip(6);
            ++p_;
            return vector(pose.bones[bone], rotation, parts);
        });
        if (!fields || parts != 3) return false;
        pose.present[bone] = true;
        return true;
    }
    bool vector(RokokoJointPose& j, bool rotation, std::uint8_t& parts) {
        std::uint8_t components = 0;  // bits x, y, z, w of it that came
        std::array<float, 4> xyzw{};
        const bool fields = each_field([&](std::string_view k) {
            const char key = k.size() == 1 ? k[0] : '\0';
            if (key < 'w' || key > 'z') return skip(7);
            const int c = key == 'w' ? 3 : key - 'x';
            if (!rotation && c == 3) return !is_container() && skip(7);  // a position's w: read past
            float f = 0;
            if (!component(p_, f)) return false;
            components |= static_cast<std::uint8_t>(1u << c);
            xyzw[static_cast<std::size_t>(c)] = f;
            return true;
        });
        const std::uint8_t need = rotation ? 0xf : 0x7;
        if (!fields || (components & need) != need) return false;
        if (!rotation) {
            for (int a = 0; a < 3; ++a) j.p[a] = xyzw[a];
            parts |= 1;
            return true;
        }
        if (!rokoko_unit_rotation(xyzw, j.q)) return false;
        parts |= 2;
        return true;
    }

    const char* p_;
    const char* end_;
    RokokoFastRead& out_;
    bool has_version_ = false, have_actors_ = false;
    int hint_ = 0;  // where in kJointsInStudiosOrder the next joint's key is looked for first
};

}  // namespace

bool read_rokoko_fast(std::span<const std::uint8_t> datagram, RokokoFastRead& out) {
    out.fps = 0;
    out.timestamp = std::numeric_limits<double>::quiet_NaN();
    out.actors = 0;
    const char* begin = reinterpret_cast<const char*>(datagram.data());
    FastReader reader(begin, begin + datagram.size(), out);
    return reader.read();
}

}  // namespace kinedex::drivers
