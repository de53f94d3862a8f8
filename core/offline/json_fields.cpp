#include "kinedex/core/offline/json_fields.hpp"

#include <fmt/format.h>

#include <cmath>

#include "kinedex/core/offline/error.hpp"

namespace kinedex {

namespace {

// nlohmann's message without its "[json.exception.parse_error.101] " prefix.
std::string plain(const nlohmann::json::exception& e) {
    std::string s = e.what();
    const auto close = s.find("] ");
    return s.rfind("[json.exception.", 0) == 0 && close != std::string::npos ? s.substr(close + 2) : s;
}

std::string type_of(const nlohmann::json& v) {
    return v.is_null()      ? "null"
           : v.is_string()  ? "a string"
           : v.is_boolean() ? "a boolean"
           : v.is_number()  ? "a number"
           : v.is_array()   ? "an array"
                            : "an object";
}

std::string range_text(double lo, double hi) {
    return fmt::format("a number from {:g} to {:g}", lo, hi);
}

}  // namespace

nlohmann::json parse_json_file(const std::string& path, const std::string& text) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        fail_at_byte(path, e.byte, "not valid JSON (" + plain(e) + ")");
    } catch (const nlohmann::json::exception& e) {  // a number too large for a double, say
        fail_in_file(path, "not valid JSON (" + plain(e) + ")");
    }
}

JsonFields::JsonFields(const std::string& path, const nlohmann::json& j, std::string where)
    : path_(path), j_(j), where_(std::move(where)) {
    if (!j.is_object())
        fail_in_file(
            path, (where_.empty() ? std::string("the file") : "field '" + where_.substr(0, where_.size() - 1) + "'") +
                      " must be a JSON object, got " + type_of(j));
}

void JsonFields::fail(const std::string& field, const std::string& message) const {
    fail_in_file(path_, "field '" + where_ + field + "' " + message);
}

const nlohmann::json& JsonFields::at(const char* name) const {
    if (!has(name)) fail(name, "is missing");
    return j_.at(name);
}

std::string JsonFields::text(const char* name) const {
    const nlohmann::json& v = at(name);
    if (!v.is_string()) fail(name, "must be a string, got " + type_of(v));
    return v.get<std::string>();
}

std::string JsonFields::text_or(const char* name, const std::string& fallback) const {
    return has(name) ? text(name) : fallback;
}

double JsonFields::number(const char* name, double lo, double hi) const {
    return number_in(at(name), name, lo, hi);
}

double JsonFields::number_or(const char* name, double fallback, double lo, double hi) const {
    return has(name) ? number(name, lo, hi) : fallback;
}

bool JsonFields::flag_or(const char* name, bool fallback) const {
    if (!has(name)) return fallback;
    const nlohmann::json& v = j_.at(name);
    if (!v.is_boolean()) fail(name, "must be true or false, got " + type_of(v));
    return v.get<bool>();
}

std::vector<std::string> JsonFields::texts_or(const char* name) const {
    std::vector<std::string> out;
    if (!has(name)) return out;
    const nlohmann::json& v = j_.at(name);
    if (!v.is_array()) fail(name, "must be an array of strings, got " + type_of(v));
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_string()) fail(fmt::format("{}[{}]", name, i), "must be a string, got " + type_of(v[i]));
        out.push_back(v[i].get<std::string>());
    }
    return out;
}

double JsonFields::number_in(const nlohmann::json& v, const std::string& item, double lo, double hi) const {
    if (!v.is_number()) fail(item, "must be " + range_text(lo, hi) + ", got " + type_of(v));
    const double x = v.get<double>();
    if (!(x >= lo && x <= hi)) fail(item, fmt::format("must be {}, got {:g}", range_text(lo, hi), x));
    return x;
}

std::vector<double> JsonFields::numbers_in(const nlohmann::json& v, const std::string& what, double lo, double hi,
                                           std::optional<double> null_as) const {
    if (!v.is_array()) fail(what, "must be an array of numbers, got " + type_of(v));
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i)
        out.push_back(v[i].is_null() && null_as ? *null_as : number_in(v[i], fmt::format("{}[{}]", what, i), lo, hi));
    return out;
}

std::vector<double> JsonFields::numbers(const char* name, double lo, double hi, std::optional<double> null_as) const {
    return numbers_in(at(name), name, lo, hi, null_as);
}

}  // namespace kinedex
