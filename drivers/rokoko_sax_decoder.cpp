#include "kinedex/drivers/rokoko_sax_decoder.hpp"

#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>

namespace kinedex::drivers {
namespace {

// A byte iterator that tells the reader how far the parser has read: the offset of a
// fault found in a value is where its token ends.
struct TrackedBytes {
    using iterator_category = std::forward_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;
    const char* p = nullptr;
    const char** read = nullptr;
    reference operator*() const {
        *read = p;
        return *p;
    }
    TrackedBytes& operator++() {
        ++p;
        return *this;
    }
    TrackedBytes operator++(int) {
        TrackedBytes before = *this;
        ++p;
        return before;
    }
    bool operator==(const TrackedBytes& o) const { return p == o.p; }
    bool operator!=(const TrackedBytes& o) const { return p != o.p; }
};

int bone_of_joint(std::string_view name) {
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (kRokokoJointOfBone[b] != nullptr && name == kRokokoJointOfBone[b]) return b;
    return -1;
}

}  // namespace

// nlohmann-json's SAX events, read into the decoder's poses as they come.
class RokokoSaxDecoder::Reader {
public:
    using json = nlohmann::json;
    Reader(RokokoSaxDecoder& d, const char** read, const char* begin, std::size_t size)
        : d_(d), read_(read), begin_(begin), size_(size) {}

    // SAX interface.
    bool null() { return scalar(false, 0); }
    bool boolean(bool) { return scalar(false, 0); }
    bool number_integer(json::number_integer_t v) { return scalar(true, static_cast<double>(v)); }
    bool number_unsigned(json::number_unsigned_t v) { return scalar(true, static_cast<double>(v)); }
    bool number_float(json::number_float_t v, const json::string_t&) { return scalar(true, v); }
    bool binary(json::binary_t&) { return scalar(false, 0); }
    bool string(json::string_t& s) {
        if (top() == In::actor && key_ == Key::name) {
            has_name_ = true;
            name_fits_ = s.size() <= static_cast<std::size_t>(RokokoPose::kMaxNameBytes);
            if (name_fits_) {
                std::memcpy(d_.current_.name.data(), s.data(), s.size());
                d_.current_.name[s.size()] = '\0';
            }
            return true;
        }
        return scalar(false, 0);
    }
    bool start_object(std::size_t) {
        In next = In::skip;
        if (depth_ == 0) {
            next = In::root;
        } else {
            switch (top()) {
                case In::root:
                    if (key_ == Key::scene) next = In::scene;
                    break;
                case In::actors:
                    next = In::actor;
                    start_actor();
                    break;
                case In::actor:
                    if (key_ == Key::body) next = In::body;
                    break;
                case In::body:
                    if (joint_ >= 0) {
                        next = In::joint;
                        joint_parts_ = 0;
                    }
                    break;
                case In::joint:
                    if (key_ == Key::position || key_ == Key::rotation) {
                        next = In::vec;
                        rotation_ = key_ == Key::rotation;
                        components_ = 0;
                    }
                    break;
                default:
                    break;
            }
            if (next == In::skip && expects_scalar()) return fail(d_.counters_.not_json, key_name());
            if (top() == In::scene && key_ == Key::actors) return fail(d_.counters_.not_json, "scene.actors");
        }
        return push(next);
    }
    bool end_object() {
        switch (top()) {
            case In::vec:
                end_vec();
                break;
            case In::joint:
                if (joint_parts_ != 3)
                    actor_fault(d_.counters_.missing_fields, kRokokoJointOfBone[joint_], "");
                else
                    d_.current_.present[joint_] = true;
                break;
            case In::actor:
                end_actor();
                break;
            default:
                break;
        }
        --depth_;
        key_ = Key::none;
        return true;
    }
    bool start_array(std::size_t) {
        if (depth_ == 0) return fail(d_.counters_.not_json, "the datagram (an array, not an object)");
        In next = In::skip;
        if (top() == In::scene && key_ == Key::actors) {
            next = In::actors;
            have_actors_ = true;
        } else if (expects_scalar() || key_ == Key::scene || key_ == Key::body) {
            return fail(d_.counters_.not_json, key_name());
        }
        return push(next);
    }
    bool end_array() {
        --depth_;
        key_ = Key::none;
        return true;
    }
    bool key(json::string_t& k) {
        key_ = Key::other;
        switch (top()) {
            case In::root:
                if (k == "version")
                    key_ = Key::version;
                else if (k == "fps")
                    key_ = Key::fps;
                else if (k == "scene")
                    key_ = Key::scene;
                break;
            case In::scene:
                if (k == "timestamp")
                    key_ = Key::timestamp;
                else if (k == "actors")
                    key_ = Key::actors;
                break;
            case In::actor:
                if (k == "name")
                    key_ = Key::name;
                else if (k == "body")
                    key_ = Key::body;
                break;
            case In::body:
                joint_ = bone_of_joint(k);
                break;
            case In::joint:
                if (k == "position")
                    key_ = Key::position;
                else if (k == "rotation")
                    key_ = Key::rotation;
                break;
            case In::vec:
                if (k.size() == 1 && k[0] >= 'w' && k[0] <= 'z')
                    key_ = static_cast<Key>(id_of_x() + (k[0] == 'w' ? 3 : k[0] - 'x'));
                break;
            default:
                break;
        }
        return true;
    }
    bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception&) {
        // The parser counts from 1 and reads past the end when the document stops short.
        const std::size_t at = position > 0 ? position - 1 : 0;
        if (at >= size_) return fail_at(d_.counters_.truncated, size_, "the datagram (ends early)");
        return fail_at(d_.counters_.not_json, at, "the datagram (not JSON)");
    }

    // After a whole document: whether it is taken, and the pose to deliver.
    bool finish() {
        if (failed_) return false;
        if (!has_version_) return fail(d_.counters_.missing_fields, "version");
        if (!have_actors_) return fail(d_.counters_.missing_fields, "scene.actors");
        d_.counters_.other_actors += others_;
        if (!found_) {
            ++d_.counters_.without_actor;
            return true;
        }
        if (chosen_fault_counter_ != nullptr) {
            ++*chosen_fault_counter_;
            fault_ = chosen_fault_;
            return false;
        }
        for (int b = 0; b < kHumanoidBoneCount; ++b)
            if (kHumanoidBones[b].required && !d_.chosen_.present[b]) {
                ++d_.counters_.missing_joints;
                fault_ = {size_, reason_of(d_.counters_.missing_joints), kRokokoJointOfBone[b]};
                return false;
            }
        d_.chosen_.timestamp = timestamp_;
        d_.chosen_.fps = fps_;
        d_.chosen_.packet = static_cast<std::uint32_t>(d_.counters_.datagrams);
        return true;
    }
    const Fault& fault() const { return fault_; }
    bool failed() const { return failed_; }

private:
    enum class In : std::uint8_t { root, scene, actors, actor, body, joint, vec, skip };
    enum class Key : std::uint8_t {
        none,
        other,
        version,
        fps,
        scene,
        timestamp,
        actors,
        name,
        body,
        position,
        rotation,
        x,
        y,
        z,
        w
    };
    static int id_of_x() { return static_cast<int>(Key::x); }

    In top() const { return depth_ > 0 ? stack_[depth_ - 1] : In::skip; }
    bool push(In s) {
        if (depth_ == kMaxDepth) return fail(d_.counters_.too_deep, "the datagram (nested too deep)");
        stack_[depth_++] = s;
        key_ = Key::none;
        return true;
    }
    std::size_t offset() const { return static_cast<std::size_t>(*read_ - begin_); }
    // What a fault counted in `counter` (a member of the decoder's counters) is.
    const char* reason_of(const std::int64_t& counter) const {
        const RokokoCounters& c = d_.counters_;
        if (&counter == &c.truncated) return "truncated";
        if (&counter == &c.too_deep) return "nested too deep";
        if (&counter == &c.wrong_version) return "another version than 3 or 4";
        if (&counter == &c.missing_fields) return "a field missing";
        if (&counter == &c.missing_joints) return "a joint missing";
        if (&counter == &c.bad_values) return "a bad value";
        return "not JSON of Studio's layout";
    }
    bool fail(std::int64_t& counter, const char* field) { return fail_at(counter, offset(), field); }
    bool fail_at(std::int64_t& counter, std::size_t at, const char* field) {
        if (failed_) return false;
        ++counter;
        fault_ = {at, reason_of(counter), field};
        failed_ = true;
        return false;
    }
    bool expects_scalar() const {
        return key_ == Key::version || key_ == Key::fps || key_ == Key::timestamp || key_ == Key::name ||
               (top() == In::vec && key_ >= Key::x);
    }
    const char* key_name() const {
        switch (key_) {
            case Key::version:
                return "version";
            case Key::fps:
                return "fps";
            case Key::timestamp:
                return "scene.timestamp";
            case Key::name:
                return "name";
            case Key::scene:
                return "scene";
            case Key::body:
                return "body";
            default:
                return joint_ >= 0 ? kRokokoJointOfBone[joint_] : "a joint";
        }
    }
    const char* component_name() const {
        static constexpr const char* kPosition[] = {"position.x", "position.y", "position.z", "position.w"};
        static constexpr const char* kRotation[] = {"rotation.x", "rotation.y", "rotation.z", "rotation.w"};
        const int c = static_cast<int>(key_) - id_of_x();
        return rotation_ ? kRotation[c] : kPosition[c];
    }

    // A value where the layout wants one (other values are read past).
    bool scalar(bool number, double v) {
        const In in = top();
        if (in == In::root && (key_ == Key::version || key_ == Key::fps)) {
            if (!number) return fail(d_.counters_.bad_values, key_name());
            if (key_ == Key::version) {
                has_version_ = true;
                if (!(v >= 3 && v < 5)) return fail(d_.counters_.wrong_version, "version");
            } else {
                if (!(v >= 1 && v <= 1000)) return fail(d_.counters_.bad_values, "fps");
                fps_ = v;
            }
        } else if (in == In::scene && key_ == Key::timestamp) {
            if (!number || !std::isfinite(v)) return fail(d_.counters_.bad_values, "scene.timestamp");
            timestamp_ = v;
        } else if (in == In::actor && key_ == Key::name) {
            has_name_ = true;  // not a string: an actor that cannot be asked for
            name_fits_ = false;
        } else if (in == In::vec && key_ >= Key::x) {
            const int c = static_cast<int>(key_) - id_of_x();
            if (!rotation_ && c == 3) return true;  // a position's w: not Studio's, read past
            if (!number || !(std::fabs(v) <= kMaxPosition)) {
                actor_fault(d_.counters_.bad_values, kRokokoJointOfBone[joint_], component_name());
                return true;
            }
            components_ |= static_cast<std::uint8_t>(1u << c);
            vec_[c] = static_cast<float>(v);
        }
        return true;
    }
    void start_actor() {
        d_.current_.present.fill(false);
        d_.current_.name[0] = '\0';
        has_name_ = name_fits_ = false;
        actor_fault_counter_ = nullptr;
    }
    // A fault in an actor's joints refuses the datagram only if it is the followed actor's.
    void actor_fault(std::int64_t& counter, const char* field, const char* component) {
        if (actor_fault_counter_ != nullptr) return;
        actor_fault_counter_ = &counter;
        actor_fault_ = {offset(), reason_of(counter), field, component};
    }
    void end_vec() {
        const std::uint8_t need = rotation_ ? 0xf : 0x7;
        if ((components_ & need) != need) {
            actor_fault(d_.counters_.missing_fields, kRokokoJointOfBone[joint_], rotation_ ? "rotation" : "position");
            return;
        }
        RokokoJointPose& j = d_.current_.bones[joint_];
        if (!rotation_) {
            for (int a = 0; a < 3; ++a) j.p[a] = vec_[a];
            joint_parts_ |= 1;
            return;
        }
        float n = 0;
        for (int a = 0; a < 4; ++a) n += vec_[a] * vec_[a];
        if (!(std::fabs(n - 1) <= kUnitTolerance)) {
            actor_fault(d_.counters_.bad_values, kRokokoJointOfBone[joint_], "rotation (not a unit quaternion)");
            return;
        }
        const float inv = 1.0f / std::sqrt(n);
        for (int a = 0; a < 4; ++a) j.q[a] = vec_[a] * inv;
        joint_parts_ |= 2;
    }
    void end_actor() {
        const bool followable = has_name_ && name_fits_;
        const char* name = d_.current_.name.data();
        if (followable && d_.followed_[0] == '\0' && !found_ && actor_fault_counter_ == nullptr)
            std::memcpy(d_.followed_.data(), name, std::strlen(name) + 1);
        if (followable && !found_ && std::strcmp(name, d_.followed_.data()) == 0) {
            found_ = true;
            d_.chosen_ = d_.current_;
            chosen_fault_counter_ = actor_fault_counter_;
            chosen_fault_ = actor_fault_;
        } else {
            ++others_;
            if (followable && actor_fault_counter_ == nullptr) d_.listener_.other_actor(name);
        }
    }

    RokokoSaxDecoder& d_;
    const char** read_;
    const char* begin_;
    std::size_t size_;
    std::array<In, kMaxDepth> stack_{};
    int depth_ = 0;
    Key key_ = Key::none;
    int joint_ = -1;                // the bone of the joint being read (-1: a joint not read)
    std::uint8_t joint_parts_ = 0;  // bit 0: its position came, bit 1: its rotation
    bool rotation_ = false;         // the object being read is a rotation (else a position)
    std::uint8_t components_ = 0;   // bits x, y, z, w of it that came
    std::array<float, 4> vec_{};
    bool has_name_ = false, name_fits_ = false;
    std::int64_t* actor_fault_counter_ = nullptr;  // the first fault in the actor being read
    Fault actor_fault_;
    bool found_ = false;  // the followed actor was read
    std::int64_t* chosen_fault_counter_ = nullptr;
    Fault chosen_fault_;
    std::int64_t others_ = 0;
    bool has_version_ = false, have_actors_ = false;
    double fps_ = 0, timestamp_ = std::numeric_limits<double>::quiet_NaN();
    bool failed_ = false;
    Fault fault_;
};

RokokoSaxDecoder::RokokoSaxDecoder(Listener& listener, std::string_view actor) : listener_(listener) {
    if (actor.size() <= static_cast<std::size_t>(RokokoPose::kMaxNameBytes)) {
        std::memcpy(requested_.data(), actor.data(), actor.size());
        requested_[actor.size()] = '\0';
    } else {
        // Never matched: no name Studio sends that fits is this long.
        std::memset(requested_.data(), 1, requested_.size() - 1);
    }
    followed_ = requested_;
}

void RokokoSaxDecoder::restart() {
    followed_ = requested_;
}

Fault RokokoSaxDecoder::feed(std::span<const std::uint8_t> d) {
    ++counters_.datagrams;
    if (d.size() > kMaxDatagramBytes) {
        ++counters_.oversized;
        return {kMaxDatagramBytes, "too large", "the datagram (too large)"};
    }
    // An LZ4 frame's magic number (0x184D2204, little-endian): Studio sends LZ4 when set so.
    if (d.size() >= 4 && d[0] == 0x04 && d[1] == 0x22 && d[2] == 0x4d && d[3] == 0x18) {
        ++counters_.compressed;
        return {0, "LZ4-compressed", "the datagram (LZ4-compressed; set Studio's stream to JSON v3)"};
    }
    const char* begin = reinterpret_cast<const char*>(d.data());
    const char* read = begin;
    chosen_.present.fill(false);
    Reader reader(*this, &read, begin, d.size());
    nlohmann::json::sax_parse(TrackedBytes{begin, &read}, TrackedBytes{begin + d.size(), &read}, &reader,
                              nlohmann::json::input_format_t::json, true);
    if (!reader.finish()) return reader.fault();
    if (chosen_.present[static_cast<int>(HumanoidBone::hips)]) {
        ++counters_.frames;
        listener_.pose(chosen_);
    }
    return {};
}

}  // namespace kinedex::drivers
