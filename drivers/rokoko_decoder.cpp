#include "kinedex/drivers/rokoko_decoder.hpp"

#include <simdjson.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <string_view>

#include "kinedex/drivers/detail/json_chars.hpp"
#include "kinedex/drivers/detail/rokoko_fast_reader.hpp"
#include "kinedex/drivers/rokoko_json_faults.hpp"

namespace kinedex::drivers {
namespace {

namespace od = simdjson::ondemand;
using simdjson::error_code;

// The humanoid bone a body joint's key names, or -1 (23 of Studio's 53 joint names are
// read, the fingers and toe ends not).
int bone_of_joint(std::string_view name) {
    static const std::array<std::string_view, kHumanoidBoneCount> names = [] {
        std::array<std::string_view, kHumanoidBoneCount> out{};
        for (int b = 0; b < kHumanoidBoneCount; ++b)
            if (kRokokoJointOfBone[b] != nullptr) out[b] = kRokokoJointOfBone[b];
        return out;
    }();
    for (int b = 0; b < kHumanoidBoneCount; ++b)
        if (names[b].size() == name.size() && !name.empty() && names[b][0] == name[0] && names[b] == name) return b;
    return -1;
}

constexpr const char* kPositionPart[] = {"position.x", "position.y", "position.z", "position.w"};
constexpr const char* kRotationPart[] = {"rotation.x", "rotation.y", "rotation.z", "rotation.w"};

}  // namespace

const std::array<const char*, kHumanoidBoneCount> kRokokoJointOfBone = {"hip",
                                                                        "spine",
                                                                        nullptr,
                                                                        "chest",
                                                                        "neck",
                                                                        "head",
                                                                        "leftUpLeg",
                                                                        "leftLeg",
                                                                        "leftFoot",
                                                                        "leftToe",
                                                                        "rightUpLeg",
                                                                        "rightLeg",
                                                                        "rightFoot",
                                                                        "rightToe",
                                                                        "leftShoulder",
                                                                        "leftUpperArm",
                                                                        "leftLowerArm",
                                                                        "leftHand",
                                                                        "leftMiddleProximal",
                                                                        "rightShoulder",
                                                                        "rightUpperArm",
                                                                        "rightLowerArm",
                                                                        "rightHand",
                                                                        "rightMiddleProximal"};

const std::array<std::array<float, 4>, kHumanoidBoneCount> kRokokoTPose = {{
    {0, 0, 0, 1},                 // Hips
    {0, 0, 1, 0},                 // Spine
    {0, 0, 1, 0},                 // Chest (no joint of Studio's)
    {0, 0, 1, 0},                 // UpperChest
    {0, 0, 1, 0},                 // Neck
    {0, 0, 1, 0},                 // Head
    {0, 0.707f, 0, 0.707f},       // LeftUpperLeg
    {0, 0.707f, 0, 0.707f},       // LeftLowerLeg
    {0, 0.707f, -0.707f, 0},      // LeftFoot
    {0, 0.707f, -0.707f, 0},      // LeftToes
    {0, -0.707f, 0, 0.707f},      // RightUpperLeg
    {0, -0.707f, 0, 0.707f},      // RightLowerLeg
    {0, -0.707f, 0.707f, 0},      // RightFoot
    {0, -0.707f, 0.707f, 0},      // RightToes
    {0, 0, 0.707f, -0.707f},      // LeftShoulder
    {-0.5f, -0.5f, 0.5f, -0.5f},  // LeftUpperArm
    {-0.5f, -0.5f, 0.5f, -0.5f},  // LeftLowerArm
    {-0.5f, -0.5f, 0.5f, -0.5f},  // LeftHand
    {-0.5f, -0.5f, 0.5f, -0.5f},  // LeftMiddleProximal
    {0, 0, 0.707f, 0.707f},       // RightShoulder
    {0.5f, -0.5f, 0.5f, 0.5f},    // RightUpperArm
    {0.5f, -0.5f, 0.5f, 0.5f},    // RightLowerArm
    {0.5f, -0.5f, 0.5f, 0.5f},    // RightHand
    {0.5f, -0.5f, 0.5f, 0.5f},    // RightMiddleProximal
}};

// simdjson's parser and the datagram's padded copy: allocated once, with the decoder.
struct RokokoDecoder::Json {
    od::parser parser{kMaxDatagramBytes};
    std::unique_ptr<char[]> buffer{new char[kMaxDatagramBytes + simdjson::SIMDJSON_PADDING]};
    Json() {
        // Deep enough that the reader's own bound (kMaxDepth) always refuses first.
        if (parser.allocate(kMaxDatagramBytes, 4 * kMaxDepth) != simdjson::SUCCESS) throw std::bad_alloc();
    }
};

// One datagram's walk over simdjson's On-Demand document, in document order: every value
// is visited (what is read past is checked to be JSON as a strict parser would), the
// followed actors' joints are read into their poses, and the first fault found stops it.
class RokokoDecoder::Reader {
public:
    Reader(RokokoDecoder& d, od::document& doc, const char* begin, std::size_t size)
        : d_(d), doc_(doc), begin_(begin), size_(size) {}

    // The whole document; false on a fault that refuses the datagram (fault()).
    bool read() {
        od::json_type type = od::json_type::null;
        if (const error_code e = doc_.type().get(type)) return json_error(e, begin_);
        if (type == od::json_type::array)
            return fail(d_.counters_.not_json, first_token(), "the datagram (an array, not an object)");
        if (type != od::json_type::object) return root_scalar(type);
        od::value root;
        if (const error_code e = doc_.get_value().get(root)) return json_error(e, nullptr);
        const bool fields = each_field(root, [&](std::string_view k, od::value& v) {
            if (k == "version") return read_version(v);
            if (k == "fps") return read_fps(v);
            if (k == "scene") return read_scene(v);
            return skip_value(v, 1);
        });
        return fields && at_end();
    }

    // After a whole document: whether it is taken, and the poses to deliver.
    bool finish() {
        if (!has_version_) return fail_at(d_.counters_.missing_fields, size_ - 1, "version");
        if (!have_actors_) return fail_at(d_.counters_.missing_fields, size_ - 1, "scene.actors");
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
        if (const int b = missing_required(d_.chosen_); b >= 0) {
            ++d_.counters_.missing_joints;
            fault_ = {size_, "a joint missing", kRokokoJointOfBone[b]};
            return false;
        }
        stamp(d_.chosen_);
        return true;
    }
    // Whether the whole document was read (the other followed actors may have their poses).
    bool read_whole() const { return !failed_ && has_version_ && have_actors_; }
    void stamp(RokokoPose& p) const {
        p.timestamp = timestamp_;
        p.fps = fps_;
        p.packet = static_cast<std::uint32_t>(d_.counters_.datagrams);
    }
    static int missing_required(const RokokoPose& p) {
        for (int b = 0; b < kHumanoidBoneCount; ++b)
            if (kHumanoidBones[b].required && !p.present[b]) return b;
        return -1;
    }
    // A datagram simdjson's first stage refused (its index of the document's structure).
    void refuse_unparsed(error_code e) {
        if (e == simdjson::UTF8_ERROR || e == simdjson::UNESCAPED_CHARS) {
            json_error(e, nullptr);
        } else if (e == simdjson::UNCLOSED_STRING) {
            const RokokoJsonFault f = locate_unclosed_string(begin_, size_);
            if (f.truncated)
                fail_at(d_.counters_.truncated, size_, "the datagram (ends early)");
            else
                fail_at(d_.counters_.not_json, f.offset, "the datagram (not JSON)");
        } else if (e == simdjson::EMPTY) {
            fail_at(d_.counters_.truncated, size_, "the datagram (ends early)");
        } else {
            fail_at(d_.counters_.not_json, 0, "the datagram (not JSON)");
        }
    }
    const Fault& fault() const { return fault_; }
    // A datagram the fast reader read whole (drivers/detail/rokoko_fast_reader.hpp): its actors
    // taken in order, as read() takes each at its end.
    void take(const RokokoFastRead& r) {
        has_version_ = have_actors_ = true;
        fps_ = r.fps;
        timestamp_ = r.timestamp;
        for (int k = 0; k < r.actors; ++k) {
            const RokokoReadActor& a = r.actor[static_cast<std::size_t>(k)];
            has_name_ = a.has_name;
            name_fits_ = a.name_fits;
            actor_fault_counter_ = nullptr;
            end_actor(a.pose);
        }
    }

private:
    // ---- faults ----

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
    std::size_t offset_of(const char* p) const {
        return p == nullptr || p < begin_ ? 0 : std::min(static_cast<std::size_t>(p - begin_), size_);
    }
    bool fail_at(std::int64_t& counter, std::size_t at, const char* field) {
        if (failed_) return false;
        ++counter;
        fault_ = {at, reason_of(counter), field};
        failed_ = true;
        return false;
    }
    bool fail(std::int64_t& counter, const char* at, const char* field) {
        return fail_at(counter, offset_of(at), field);
    }
    // simdjson's error at the token `at` (null: where the document's iterator stands):
    // truncated when the datagram ends before the document does, else not JSON.
    bool json_error(error_code e, const char* at) {
        if (e == simdjson::UTF8_ERROR || e == simdjson::UNESCAPED_CHARS) {
            const RokokoJsonFault f = locate_stage1_fault(begin_, size_, e == simdjson::UTF8_ERROR);
            return f.truncated ? fail_at(d_.counters_.truncated, size_, "the datagram (ends early)")
                               : fail_at(d_.counters_.not_json, f.offset, "the datagram (not JSON)");
        }
        if (at == nullptr) {  // where the document's iterator stands
            const char* here = nullptr;
            at = doc_.current_location().get(here) == simdjson::SUCCESS ? here : begin_ + size_;
        }
        if (e == simdjson::EMPTY || e == simdjson::INCOMPLETE_ARRAY_OR_OBJECT || is_last_token(begin_, size_, at))
            return fail_at(d_.counters_.truncated, size_, "the datagram (ends early)");
        return fail(d_.counters_.not_json, at, "the datagram (not JSON)");
    }
    const char* first_token() const {
        const char* p = begin_;
        while (p < begin_ + size_ && detail::is_json_blank(*p)) ++p;
        return p;
    }
    // A fault in an actor's joints refuses the datagram only if it is a followed actor's.
    void actor_fault(std::int64_t& counter, const char* at, const char* field, const char* part) {
        if (actor_fault_counter_ != nullptr) return;
        actor_fault_counter_ = &counter;
        actor_fault_ = {offset_of(at), reason_of(counter), field, part};
    }

    // ---- values ----

    // The field of an object's iteration where it lies (a copy costs a stall: simdjson's
    // value is written in pieces and read back whole).
    static od::field& in_place(simdjson::simdjson_result<od::field>& f) {
        return const_cast<od::field&>(f.value_unsafe());
    }

    static const char* start_of(od::value& v) { return v.raw_json_token().data(); }
    // Nothing but blanks after the document.
    // (simdjson 3.0's document says it is at its end by having no location.)
    bool at_end() {
        const char* here = nullptr;
        if (doc_.current_location().get(here) == simdjson::OUT_OF_BOUNDS) return true;
        return fail(d_.counters_.not_json, here, "the datagram (not JSON)");
    }
    // A key as the parser's text (a key with escapes unescaped, which checks them).
    bool key_of(od::field& field, std::string_view& k) {
        const char* raw = field.key().raw();
        const char* p = raw;
        while (*p != '"' && *p != '\\') ++p;
        if (*p == '"') {
            k = {raw, static_cast<std::size_t>(p - raw)};
            return true;
        }
        if (const error_code e = field.unescaped_key().get(k)) return json_error(e, raw - 1);
        return true;
    }
    // Each field of the object v, in order, read by on_field(key, value), which returns false
    // on a fault that refuses the datagram; false then, or on a fault of the object itself.
    template <typename OnField>
    bool each_field(od::value& v, OnField&& on_field) {
        od::object o;
        if (const error_code e = v.get_object().get(o)) return json_error(e, nullptr);
        for (auto f : o) {
            if (const error_code e = f.error()) return json_error(e, nullptr);
            od::field& field = in_place(f);
            std::string_view k;
            if (!key_of(field, k) || !on_field(k, field.value())) return false;
        }
        return true;
    }
    // A number as a strict parser reads it: correctly rounded, "-0" the integer 0 (+0.0, as
    // nlohmann-json read it before), one too large for a double not JSON.
    bool number(od::value& v, double& out) {
        const char* at = start_of(v);
        const error_code e = v.get_double().get(out);
        if (e != simdjson::SUCCESS) return json_error(e, at);
        if (!std::isfinite(out)) return json_error(simdjson::NUMBER_ERROR, at);
        if (out == 0 && std::signbit(out) && is_integer_token(at)) out = 0;
        return true;
    }
    // Reads past a scalar, checking it is JSON; `is_number` and `value` say what it was.
    bool scalar(od::value& v, od::json_type type, bool& is_number, double& value) {
        is_number = false;
        switch (type) {
            case od::json_type::number:
                is_number = true;
                return number(v, value);
            case od::json_type::string: {
                const std::string_view raw = v.raw_json_token();
                if (std::memchr(raw.data() + 1, '\\', raw.size() - 1) == nullptr) {
                    od::raw_json_string s;
                    if (const error_code e = v.get_raw_json_string().get(s)) return json_error(e, raw.data());
                    return true;
                }
                std::string_view s;
                if (const error_code e = v.get_string().get(s)) return json_error(e, raw.data());
                return true;
            }
            case od::json_type::boolean: {
                const char* at = start_of(v);
                bool b;
                if (const error_code e = v.get_bool().get(b)) return json_error(e, at);
                return true;
            }
            case od::json_type::null: {
                const char* at = start_of(v);
                bool null = false;
                const error_code e = v.is_null().get(null);
                if (e || !null) return json_error(e ? e : simdjson::N_ATOM_ERROR, at);
                return true;
            }
            default:
                return json_error(simdjson::TAPE_ERROR, start_of(v));
        }
    }
    bool type_of(od::value& v, od::json_type& type) {
        if (const error_code e = v.type().get(type)) return json_error(e, start_of(v));
        return true;
    }
    static bool is_container(od::json_type t) { return t == od::json_type::object || t == od::json_type::array; }
    // Opening a container inside `depth` of them.
    bool deeper(int depth, const char* at) {
        if (depth < kMaxDepth) return true;
        return fail(d_.counters_.too_deep, at, "the datagram (nested too deep)");
    }
    // Any value read past (inside `depth` containers), every part of it checked.
    bool skip_value(od::value& v, int depth) {
        od::json_type type = od::json_type::null;
        if (!type_of(v, type)) return false;
        if (type == od::json_type::object) {
            if (!deeper(depth, start_of(v))) return false;
            return each_field(v, [&](std::string_view, od::value& field) { return skip_value(field, depth + 1); });
        }
        if (type == od::json_type::array) {
            if (!deeper(depth, start_of(v))) return false;
            od::array a;
            if (const error_code e = v.get_array().get(a)) return json_error(e, nullptr);
            for (auto element : a) {
                od::value item;
                if (const error_code e = std::move(element).get(item)) return json_error(e, nullptr);
                if (!skip_value(item, depth + 1)) return false;
            }
            return true;
        }
        bool is_number = false;
        double value = 0;
        return scalar(v, type, is_number, value);
    }
    // A scalar the layout wants (a container there is not Studio's layout): false on a
    // fault; `is_number` and `value` say what it was.
    bool wanted_scalar(od::value& v, const char* field, bool& is_number, double& value) {
        od::json_type type = od::json_type::null;
        if (!type_of(v, type)) return false;
        if (is_container(type)) return fail(d_.counters_.not_json, start_of(v), field);
        return scalar(v, type, is_number, value);
    }
    bool root_scalar(od::json_type type) {
        // A document that is one scalar: read past, then the fields are missing.
        const char* at = first_token();
        switch (type) {
            case od::json_type::number: {
                double x = 0;
                if (const error_code e = doc_.get_double().get(x)) return json_error(e, at);
                if (!std::isfinite(x)) return json_error(simdjson::NUMBER_ERROR, at);
                return true;
            }
            case od::json_type::string: {
                std::string_view s;
                if (const error_code e = doc_.get_string().get(s)) return json_error(e, at);
                return at_end();
            }
            case od::json_type::boolean: {
                bool b;
                if (const error_code e = doc_.get_bool().get(b)) return json_error(e, at);
                return true;
            }
            case od::json_type::null: {
                bool null = false;
                const error_code e = doc_.is_null().get(null);
                if (e || !null) return json_error(e ? e : simdjson::N_ATOM_ERROR, at);
                return at_end();
            }
            default:
                return json_error(simdjson::TAPE_ERROR, at);
        }
    }

    // ---- the layout ----

    bool read_version(od::value& v) {
        const char* at = start_of(v);
        bool is_number = false;
        double x = 0;
        if (!wanted_scalar(v, "version", is_number, x)) return false;
        if (!is_number) return fail(d_.counters_.bad_values, at, "version");
        has_version_ = true;
        if (!(x >= 3 && x < 5)) return fail(d_.counters_.wrong_version, at, "version");
        return true;
    }
    bool read_fps(od::value& v) {
        const char* at = start_of(v);
        bool is_number = false;
        double x = 0;
        if (!wanted_scalar(v, "fps", is_number, x)) return false;
        if (!is_number || !(x >= 1 && x <= 1000)) return fail(d_.counters_.bad_values, at, "fps");
        fps_ = x;
        return true;
    }
    bool read_scene(od::value& v) {
        od::json_type type = od::json_type::null;
        if (!type_of(v, type)) return false;
        if (type == od::json_type::array) return fail(d_.counters_.not_json, start_of(v), "scene");
        if (type != od::json_type::object) return skip_value(v, 1);
        return each_field(v, [&](std::string_view k, od::value& value) {
            if (k == "timestamp") {
                const char* at = start_of(value);
                bool is_number = false;
                double x = 0;
                if (!wanted_scalar(value, "scene.timestamp", is_number, x)) return false;
                if (!is_number || !std::isfinite(x)) return fail(d_.counters_.bad_values, at, "scene.timestamp");
                timestamp_ = x;
                return true;
            }
            if (k == "actors") return read_actors(value);
            return skip_value(value, 2);
        });
    }
    bool read_actors(od::value& v) {
        od::json_type type = od::json_type::null;
        if (!type_of(v, type)) return false;
        if (type == od::json_type::object) return fail(d_.counters_.not_json, start_of(v), "scene.actors");
        if (type != od::json_type::array) return skip_value(v, 2);
        have_actors_ = true;
        if (!deeper(2, start_of(v))) return false;
        od::array a;
        if (const error_code e = v.get_array().get(a)) return json_error(e, nullptr);
        for (auto element : a) {
            od::value item;
            if (const error_code e = std::move(element).get(item)) return json_error(e, nullptr);
            od::json_type t = od::json_type::null;
            if (!type_of(item, t)) return false;
            if (!(t == od::json_type::object ? read_actor(item) : skip_value(item, 3))) return false;
        }
        return true;
    }
    bool read_actor(od::value& v) {
        RokokoPose& current = d_.current_;
        current.present.fill(false);
        current.bones.fill(RokokoJointPose{});
        current.name[0] = '\0';
        has_name_ = name_fits_ = false;
        actor_fault_counter_ = nullptr;
        if (!deeper(3, start_of(v))) return false;
        const bool fields = each_field(v, [&](std::string_view k, od::value& value) {
            if (k == "name") return read_name(value);
            if (k != "body") return skip_value(value, 4);
            od::json_type type = od::json_type::null;
            if (!type_of(value, type)) return false;
            if (type == od::json_type::array) return fail(d_.counters_.not_json, start_of(value), "body");
            return type == od::json_type::object ? read_body(value) : skip_value(value, 4);
        });
        if (!fields) return false;
        end_actor(d_.current_);
        return true;
    }
    bool read_name(od::value& v) {
        od::json_type type = od::json_type::null;
        if (!type_of(v, type)) return false;
        if (is_container(type)) return fail(d_.counters_.not_json, start_of(v), "name");
        has_name_ = true;
        if (type != od::json_type::string) {  // not a string: an actor that cannot be asked for
            name_fits_ = false;
            bool is_number = false;
            double x = 0;
            return scalar(v, type, is_number, x);
        }
        const char* at = start_of(v);
        std::string_view s;
        if (const error_code e = v.get_string().get(s)) return json_error(e, at);
        name_fits_ = s.size() <= static_cast<std::size_t>(RokokoPose::kMaxNameBytes);
        if (name_fits_) {
            std::memcpy(d_.current_.name.data(), s.data(), s.size());
            d_.current_.name[s.size()] = '\0';
        }
        return true;
    }
    bool read_body(od::value& v) {
        if (!deeper(4, start_of(v))) return false;
        return each_field(v, [&](std::string_view k, od::value& value) {
            const int bone = bone_of_joint(k);
            if (bone >= 0) {
                od::json_type type = od::json_type::null;
                if (!type_of(value, type)) return false;
                if (type == od::json_type::object) return read_joint(value, bone);
            }
            return skip_value(value, 5);
        });
    }
    bool read_joint(od::value& v, int bone) {
        const char* at = start_of(v);
        if (!deeper(5, at)) return false;
        std::uint8_t parts = 0;  // bit 0: its position came, bit 1: its rotation
        const bool fields = each_field(v, [&](std::string_view k, od::value& value) {
            const bool position = k == "position", rotation = !position && k == "rotation";
            if (position || rotation) {
                od::json_type type = od::json_type::null;
                if (!type_of(value, type)) return false;
                if (type == od::json_type::object) return read_vector(value, bone, rotation, parts);
            }
            return skip_value(value, 6);
        });
        if (!fields) return false;
        if (parts != 3)
            actor_fault(d_.counters_.missing_fields, at, kRokokoJointOfBone[bone], "");
        else
            d_.current_.present[bone] = true;
        return true;
    }
    bool read_vector(od::value& v, int bone, bool rotation, std::uint8_t& parts) {
        const char* at = start_of(v);
        if (!deeper(6, at)) return false;
        const char* joint = kRokokoJointOfBone[bone];
        std::uint8_t components = 0;  // bits x, y, z, w of it that came
        std::array<float, 4> xyzw{};
        od::object o;
        if (const error_code e = v.get_object().get(o)) return json_error(e, nullptr);
        for (auto f : o) {
            if (const error_code e = f.error()) return json_error(e, nullptr);
            od::field& field = in_place(f);
            od::value& value = field.value();
            // A key of one character (a backslash there would escape the quote after it).
            const char* raw = field.key().raw();
            char key = raw[0] != '\\' && raw[1] == '"' ? raw[0] : '\0';
            if (key == '\0') {
                std::string_view k;
                if (!key_of(field, k)) return false;
                if (k.size() == 1) key = k[0];
            }
            if (key < 'w' || key > 'z') {
                if (!skip_value(value, 7)) return false;
                continue;
            }
            const int c = key == 'w' ? 3 : key - 'x';
            bool is_number = false;
            double x = 0;
            // The common case first: a number (a value of another kind is left unread by
            // get_double, and read below).
            const error_code read = value.get_double().get(x);
            if (read == simdjson::SUCCESS) {
                if (!std::isfinite(x)) return json_error(simdjson::NUMBER_ERROR, start_of(value));
                if (x == 0 && std::signbit(x) && is_integer_token(start_of(value))) x = 0;
                is_number = true;
            } else if (!wanted_scalar(value, joint, is_number, x)) {
                return false;
            }
            if (!rotation && c == 3) continue;  // a position's w: not Studio's, read past
            if (!is_number || !(std::fabs(x) <= kMaxPosition)) {
                actor_fault(d_.counters_.bad_values, start_of(value), joint,
                            rotation ? kRotationPart[c] : kPositionPart[c]);
                continue;
            }
            components |= static_cast<std::uint8_t>(1u << c);
            xyzw[c] = static_cast<float>(x);
        }
        const std::uint8_t need = rotation ? 0xf : 0x7;
        if ((components & need) != need) {
            actor_fault(d_.counters_.missing_fields, at, joint, rotation ? "rotation" : "position");
            return true;
        }
        RokokoJointPose& j = d_.current_.bones[bone];
        if (!rotation) {
            for (int a = 0; a < 3; ++a) j.p[a] = xyzw[a];
            parts |= 1;
            return true;
        }
        if (!rokoko_unit_rotation(xyzw, j.q)) {
            actor_fault(d_.counters_.bad_values, at, joint, "rotation (not a unit quaternion)");
            return true;
        }
        parts |= 2;
        return true;
    }
    // The actor just read (`actor`: its pose): followed, also followed, or another.
    void end_actor(const RokokoPose& actor) {
        const bool followable = has_name_ && name_fits_;
        const char* name = actor.name.data();
        if (followable && d_.followed_[0] == '\0' && !found_ && actor_fault_counter_ == nullptr)
            std::memcpy(d_.followed_.data(), name, std::strlen(name) + 1);
        if (followable && !found_ && std::strcmp(name, d_.followed_.data()) == 0) {
            found_ = true;
            d_.chosen_ = actor;
            chosen_fault_counter_ = actor_fault_counter_;
            chosen_fault_ = actor_fault_;
        } else {
            ++others_;
            if (followable && actor_fault_counter_ == nullptr) d_.listener_.other_actor(name);
        }
        // The actors followed besides (one may have been added by other_actor just now).
        if (!followable) return;
        for (int k = 0; k < d_.also_count_; ++k) {
            AlsoFollowed& a = d_.also_[static_cast<std::size_t>(k)];
            if (a.found || std::strcmp(name, a.name.data()) != 0) continue;
            a.found = true;
            a.faulty = actor_fault_counter_ != nullptr;
            if (!a.faulty) a.pose = actor;
        }
    }

    RokokoDecoder& d_;
    od::document& doc_;
    const char* begin_;
    std::size_t size_;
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

RokokoDecoder::RokokoDecoder(Listener& listener, std::string_view actor)
    : listener_(listener), json_(std::make_unique<Json>()), fast_(std::make_unique<RokokoFastRead>()) {
    if (actor.size() <= static_cast<std::size_t>(RokokoPose::kMaxNameBytes)) {
        std::copy_n(actor.begin(), actor.size(), requested_.begin());  // actor.data() may be null
        requested_[actor.size()] = '\0';
    } else {
        // Never matched: no name Studio sends that fits is this long.
        std::memset(requested_.data(), 1, requested_.size() - 1);
    }
    followed_ = requested_;
}

RokokoDecoder::~RokokoDecoder() = default;

void RokokoDecoder::read_generally_only(bool general) {
    if (general)
        fast_.reset();
    else if (fast_ == nullptr)
        fast_ = std::make_unique<RokokoFastRead>();
}

void RokokoDecoder::restart() {
    followed_ = requested_;
}

bool RokokoDecoder::also_follow(Listener& listener, std::string_view actor) {
    assert(!actor.empty() && actor.size() <= static_cast<std::size_t>(RokokoPose::kMaxNameBytes));
    if (also_count_ == kMaxAlsoFollowed) return false;
    AlsoFollowed& a = also_[static_cast<std::size_t>(also_count_++)];
    a.listener = &listener;
    std::memcpy(a.name.data(), actor.data(), actor.size());
    a.name[actor.size()] = '\0';
    a.found = false;
    return true;
}

Fault RokokoDecoder::feed(std::span<const std::uint8_t> d) {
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
    chosen_.present.fill(false);
    for (int k = 0; k < also_count_; ++k) also_[static_cast<std::size_t>(k)].found = false;

    od::document doc;
    if (fast_ != nullptr && read_rokoko_fast(d, *fast_)) {
        Reader reader(*this, doc, reinterpret_cast<const char*>(d.data()), d.size());
        reader.take(*fast_);
        return deliver(reader, true);
    }
    // The general reader: the padded copy (simdjson reads up to SIMDJSON_PADDING bytes
    // past the end, which are blanks, never a previous datagram's bytes, which would read
    // as its continuation).
    char* begin = json_->buffer.get();
    std::copy_n(d.begin(), d.size(), begin);  // d.data() may be null (an empty datagram)
    std::memset(begin + d.size(), ' ', simdjson::SIMDJSON_PADDING);
    const error_code parsed = json_->parser.iterate(begin, d.size(), d.size() + simdjson::SIMDJSON_PADDING).get(doc);
    Reader reader(*this, doc, begin, d.size());
    bool whole = false;
    if (parsed != simdjson::SUCCESS) {
        // Stage 1 refused it (simdjson's index of the document's structure).
        reader.refuse_unparsed(parsed);
    } else if (reader.read()) {
        whole = true;
    }
    return deliver(reader, whole);
}

Fault RokokoDecoder::deliver(Reader& reader, bool whole) {
    const bool taken = whole && reader.finish();
    if (taken && chosen_.present[static_cast<int>(HumanoidBone::hips)]) {
        ++counters_.frames;
        listener_.pose(chosen_);
    }
    // The actors followed besides: each as its own decoder would have taken it.
    if (whole && reader.read_whole())
        for (int k = 0; k < also_count_; ++k) {
            AlsoFollowed& a = also_[static_cast<std::size_t>(k)];
            if (!a.found || a.faulty || Reader::missing_required(a.pose) >= 0) continue;
            reader.stamp(a.pose);
            a.listener->pose(a.pose);
        }
    return taken ? Fault{} : reader.fault();
}

}  // namespace kinedex::drivers
