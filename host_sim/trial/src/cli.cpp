// cli.cpp - see cli.hpp.
#include "wb/trial/cli.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace wb::trial {

void usage_error(const char* prog, const std::string& msg) {
    std::fprintf(stderr, "%s: %s (see --help)\n", prog, msg.c_str());
    std::exit(2);
}

double parse_number(const std::string& opt, const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
        throw std::invalid_argument(opt + ": '" + s + "' is not a number");
    return v;
}

std::string option_value(const char* prog, int argc, char** argv, int* i) {
    if (*i + 1 >= argc) usage_error(prog, std::string(argv[*i]) + " needs a value");
    return argv[++*i];
}

void write_text_file(const std::string& path, const std::string& text) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    const bool ok = std::fputs(text.c_str(), f) >= 0 && std::fputc('\n', f) != EOF;
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("cannot write " + path);
}

}  // namespace wb::trial
