// json.hpp - the planner's tiny JSON: an emitter, and a strict parser for FLAT objects.
//
// No JSON library is installed on our machines and the interface needs little: results are
// written with JsonWriter; problems (CLI --batch lines) are flat objects whose values are
// numbers, strings, booleans, null or arrays of numbers. parse_flat_object accepts exactly that
// subset of RFC 8259 (nested objects and arrays of non-numbers are rejected with a message),
// rejects duplicate keys and trailing garbage, and reports the byte offset of any error.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace wb::planner {

class JsonWriter {
public:
    JsonWriter& begin_object();
    JsonWriter& end_object();
    JsonWriter& key(std::string_view k);
    JsonWriter& value(double v);  // non-finite -> null
    JsonWriter& value(int v);
    JsonWriter& value(bool v);
    JsonWriter& value(std::string_view s);
    JsonWriter& value(const char* s) { return value(std::string_view(s)); }
    JsonWriter& raw(std::string_view json);  // an already serialised value
    JsonWriter& array(const double* v, int n);
    const std::string& str() const { return out_; }

private:
    void separator();
    std::string out_;
    bool first_ = true;
    bool after_key_ = false;
};

std::string json_quote(std::string_view s);

struct JsonValue {
    enum class Type { kNumber, kString, kBool, kNull, kArray };
    Type type = Type::kNull;
    double number = 0;
    std::string text;          // kString; also the exact source token for kNumber
    bool boolean = false;
    std::vector<double> array;  // kArray (numbers only)
};

using FlatObject = std::vector<std::pair<std::string, JsonValue>>;

// Returns false with *error set ("offset N: ...") on any deviation from the accepted subset.
bool parse_flat_object(std::string_view text, FlatObject* out, std::string* error);

}  // namespace wb::planner
