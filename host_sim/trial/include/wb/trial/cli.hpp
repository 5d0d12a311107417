// cli.hpp - the command-line conventions shared by wb-sim and wb-planner: usage errors exit 2
// with "PROG: message (see --help)", numbers must be finite and consume the whole argument (a
// bad one throws std::invalid_argument naming the option, which the programs turn into a usage
// error), and an option's value is taken from the next argument or it is a usage error.
#pragma once

#include <string>

namespace wb::trial {

[[noreturn]] void usage_error(const char* prog, const std::string& msg);
// Throws std::invalid_argument "OPT: 'S' is not a number".
double parse_number(const std::string& opt, const std::string& s);
// argv[++*i], or a usage error naming the option when there is none.
std::string option_value(const char* prog, int argc, char** argv, int* i);
// Writes text (plus a newline) to path; throws std::runtime_error naming the path.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace wb::trial
