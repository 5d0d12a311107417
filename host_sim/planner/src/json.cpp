// json.cpp - emitter and strict flat-object parser (see json.hpp).
#include "wb/planner/json.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace wb::planner {

std::string json_quote(std::string_view s) {
    std::string out = "\"";
    for (unsigned char ch : s) {
        switch (ch) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (ch < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", ch);
                    out += buf;
                } else {
                    out += static_cast<char>(ch);
                }
        }
    }
    return out + "\"";
}

void JsonWriter::separator() {
    if (after_key_) {
        after_key_ = false;
        return;
    }
    if (!first_) out_ += ',';
    first_ = false;
}

JsonWriter& JsonWriter::begin_object() {
    separator();
    out_ += '{';
    first_ = true;
    return *this;
}

JsonWriter& JsonWriter::end_object() {
    out_ += '}';
    first_ = false;
    return *this;
}

JsonWriter& JsonWriter::key(std::string_view k) {
    separator();
    out_ += json_quote(k);
    out_ += ':';
    after_key_ = true;
    return *this;
}

JsonWriter& JsonWriter::value(double v) {
    separator();
    if (!std::isfinite(v)) {
        out_ += "null";
    } else {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", v);  // round-trips exactly
        out_ += buf;
    }
    return *this;
}

JsonWriter& JsonWriter::value(int v) {
    separator();
    out_ += std::to_string(v);
    return *this;
}

JsonWriter& JsonWriter::value(bool v) {
    separator();
    out_ += v ? "true" : "false";
    return *this;
}

JsonWriter& JsonWriter::value(std::string_view s) {
    separator();
    out_ += json_quote(s);
    return *this;
}

JsonWriter& JsonWriter::raw(std::string_view json) {
    separator();
    out_ += json;
    return *this;
}

JsonWriter& JsonWriter::array(const double* v, int n) {
    separator();
    out_ += '[';
    first_ = true;
    for (int i = 0; i < n; ++i) value(v[i]);
    out_ += ']';
    first_ = false;
    return *this;
}

namespace {

class Parser {
public:
    Parser(std::string_view text, std::string* error) : s_(text), error_(error) {}

    bool object(FlatObject* out) {
        skip_ws();
        if (!expect('{')) return false;
        skip_ws();
        if (peek() == '}') {
            ++pos_;
            return end();
        }
        for (;;) {
            skip_ws();
            std::string k;
            if (peek() != '"') return fail("expected a string key");
            if (!string(&k)) return false;
            for (const auto& kv : *out) {
                if (kv.first == k) return fail("duplicate key \"" + k + "\"");
            }
            skip_ws();
            if (!expect(':')) return false;
            skip_ws();
            JsonValue v;
            if (!value(&v, k)) return false;
            out->emplace_back(std::move(k), std::move(v));
            skip_ws();
            if (peek() == ',') {
                ++pos_;
                continue;
            }
            if (peek() == '}') {
                ++pos_;
                return end();
            }
            return fail("expected ',' or '}'");
        }
    }

private:
    char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
    bool at_end() const { return pos_ >= s_.size(); }

    bool fail(const std::string& what) {
        *error_ = "offset " + std::to_string(pos_) + ": " + what;
        return false;
    }

    bool expect(char c) {
        if (peek() != c) return fail(std::string("expected '") + c + "'");
        ++pos_;
        return true;
    }

    void skip_ws() {
        while (!at_end() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' ||
                             s_[pos_] == '\r')) {
            ++pos_;
        }
    }

    bool end() {
        skip_ws();
        return at_end() ? true : fail("trailing characters after the object");
    }

    bool literal(std::string_view word) {
        if (s_.substr(pos_, word.size()) != word) return fail("invalid literal");
        pos_ += word.size();
        return true;
    }

    bool value(JsonValue* v, const std::string& k) {
        const char c = peek();
        if (c == '"') {
            v->type = JsonValue::Type::kString;
            return string(&v->text);
        }
        if (c == 't' || c == 'f') {
            v->type = JsonValue::Type::kBool;
            v->boolean = c == 't';
            return literal(c == 't' ? "true" : "false");
        }
        if (c == 'n') {
            v->type = JsonValue::Type::kNull;
            return literal("null");
        }
        if (c == '[') {
            ++pos_;
            v->type = JsonValue::Type::kArray;
            skip_ws();
            if (peek() == ']') {
                ++pos_;
                return true;
            }
            for (;;) {
                skip_ws();
                double d;
                std::string token;
                if (!number(&d, &token)) {
                    return fail("\"" + k + "\": arrays may hold numbers only");
                }
                v->array.push_back(d);
                skip_ws();
                if (peek() == ',') {
                    ++pos_;
                    continue;
                }
                if (peek() == ']') {
                    ++pos_;
                    return true;
                }
                return fail("expected ',' or ']'");
            }
        }
        if (c == '{') return fail("\"" + k + "\": nested objects are not accepted (flat only)");
        v->type = JsonValue::Type::kNumber;
        return number(&v->number, &v->text);
    }

    // RFC 8259 number grammar, checked before strtod (which accepts more: hex, inf, nan).
    bool number(double* d, std::string* token) {
        const std::size_t start = pos_;
        if (peek() == '-') ++pos_;
        if (peek() == '0') {
            ++pos_;
        } else if (peek() >= '1' && peek() <= '9') {
            while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
        } else {
            return fail("invalid number");
        }
        if (peek() == '.') {
            ++pos_;
            if (!std::isdigit(static_cast<unsigned char>(peek()))) return fail("invalid number");
            while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
        }
        if (peek() == 'e' || peek() == 'E') {
            ++pos_;
            if (peek() == '+' || peek() == '-') ++pos_;
            if (!std::isdigit(static_cast<unsigned char>(peek()))) return fail("invalid number");
            while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
        }
        *token = std::string(s_.substr(start, pos_ - start));
        *d = std::strtod(token->c_str(), nullptr);
        if (!std::isfinite(*d)) return fail("number out of range");
        return true;
    }

    bool string(std::string* out) {
        ++pos_;  // opening quote
        for (;;) {
            if (at_end()) return fail("unterminated string");
            const char c = s_[pos_++];
            if (c == '"') return true;
            if (static_cast<unsigned char>(c) < 0x20) return fail("control character in string");
            if (c != '\\') {
                *out += c;
                continue;
            }
            if (at_end()) return fail("unterminated string");
            const char e = s_[pos_++];
            switch (e) {
                case '"': *out += '"'; break;
                case '\\': *out += '\\'; break;
                case '/': *out += '/'; break;
                case 'b': *out += '\b'; break;
                case 'f': *out += '\f'; break;
                case 'n': *out += '\n'; break;
                case 'r': *out += '\r'; break;
                case 't': *out += '\t'; break;
                case 'u': {
                    if (pos_ + 4 > s_.size()) return fail("bad \\u escape");
                    unsigned code = 0;
                    for (int i = 0; i < 4; ++i) {
                        const char h = s_[pos_++];
                        code <<= 4;
                        if (h >= '0' && h <= '9') code |= h - '0';
                        else if (h >= 'a' && h <= 'f') code |= h - 'a' + 10;
                        else if (h >= 'A' && h <= 'F') code |= h - 'A' + 10;
                        else return fail("bad \\u escape");
                    }
                    // Keys and values of this interface are ASCII; others are kept as UTF-8
                    // (surrogate pairs are not combined: not needed here).
                    if (code < 0x80) {
                        *out += static_cast<char>(code);
                    } else if (code < 0x800) {
                        *out += static_cast<char>(0xC0 | (code >> 6));
                        *out += static_cast<char>(0x80 | (code & 0x3F));
                    } else {
                        *out += static_cast<char>(0xE0 | (code >> 12));
                        *out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
                        *out += static_cast<char>(0x80 | (code & 0x3F));
                    }
                    break;
                }
                default: return fail("bad escape");
            }
        }
    }

    std::string_view s_;
    std::string* error_;
    std::size_t pos_ = 0;
};

}  // namespace

bool parse_flat_object(std::string_view text, FlatObject* out, std::string* error) {
    out->clear();
    Parser parser(text, error);
    return parser.object(out);
}

}  // namespace wb::planner
