// Reading a JSON file's fields with their types and ranges checked: every refusal is an
// InputError that names the file and the field ("p.json: field 'threshold' must be a
// number from 0 to 1000000, got -1"), never a bare nlohmann message.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace kinedex {

// Parses `text`; a syntax error names the byte, a number out of range (1e999) says so.
nlohmann::json parse_json_file(const std::string& path, const std::string& text);

class JsonFields {
public:
    // The fields of object `j` (refused when it is not one); `where` prefixes field names
    // in messages ("osc." for {"osc": {...}}).
    JsonFields(const std::string& path, const nlohmann::json& j, std::string where = "");
    bool has(const char* name) const { return j_.contains(name) && !j_.at(name).is_null(); }
    const nlohmann::json& at(const char* name) const;  // required
    std::string text(const char* name) const;
    std::string text_or(const char* name, const std::string& fallback) const;
    // A finite number in [lo, hi].
    double number(const char* name, double lo, double hi) const;
    double number_or(const char* name, double fallback, double lo, double hi) const;
    bool flag_or(const char* name, bool fallback) const;
    std::vector<std::string> texts_or(const char* name) const;  // an array of strings, or none
    // An array of numbers in [lo, hi]; null entries (a writer's infinity) read as `null_as`.
    std::vector<double> numbers(const char* name, double lo, double hi, std::optional<double> null_as = {}) const;
    // The same for an array found elsewhere (an element of a field), named `what`.
    std::vector<double> numbers_in(const nlohmann::json& array, const std::string& what, double lo, double hi,
                                   std::optional<double> null_as = {}) const;
    [[noreturn]] void fail(const std::string& field, const std::string& message) const;

private:
    double number_in(const nlohmann::json& v, const std::string& item, double lo, double hi) const;
    const std::string& path_;
    const nlohmann::json& j_;
    std::string where_;
};

}  // namespace kinedex
