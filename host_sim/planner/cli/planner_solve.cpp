// planner_solve.cpp - command-line front end of the arm posture/stiffness optimisation (eq. 19).
//
// One problem from options -> one JSON object on stdout; --batch: one JSON problem per stdin
// line -> one JSON line per input line (a result, or an error naming the field), each with its
// line number. Exit status: 0 result(s) printed (read "status" and "feasible"), 1 a problem was
// rejected (message names the field), 2 usage error.
#include <iostream>
#include <string>
#include <vector>

#include "wb/planner/problem3_io.hpp"
#include "wb/planner/problem_io.hpp"
#include "wb/planner/solver.hpp"
#include "wb/trial/cli.hpp"

using namespace wb::planner;

namespace {

constexpr const char* kProg = "planner-solve";

const char kUsage[] =
    "usage: planner-solve --rho R (--kcd K11,K12,K21,K22 | --ellipse L1,L2,THETA) [options]\n"
    "       planner-solve --problem3 '{\"normal\":[1,0,0],\"rho\":0.3,\"kcd\":[2000,5000,10000]}'\n"
    "       planner-solve --batch < problems.jsonl\n";

const char kDescription[] =
    "Arm posture and joint stiffness for a hand on the wall x = mu z + rho (Mingo Hoffman et\n"
    "al., Humanoids 2013, eq. 19). Shoulder frame: x forward, z up, metres. Angles: paper\n"
    "convention (q1 upper arm from +x towards +z, q2 forearm relative); q_urdf gives\n"
    "[ShSag, Elbj]. Numbers follow the JSON grammar, as in --batch lines.\n"
    "A 3-D problem (three-joint arm: pitch, roll, elbow; wall plane n . p = rho; fields in\n"
    "host_sim/planner/include/wb/planner/problem3_io.hpp) is one JSON object with \"normal\":\n"
    "the --problem3 value or a --batch line.\n";

const char kFooter[] =
    "Output: one JSON object: status, feasible, fallback, q, q_urdf, k_qi, k_q, cost, residuals,\n"
    "iterations, evaluations, solve_time_us, method, norm, and the geometry (elbow, hand, k_c,\n"
    "...); with --batch also \"line\", the input line it answers. A rejected problem or a result\n"
    "that is not finite: {\"status\": \"invalid_problem\", \"error\": ...} (--batch) or the message\n"
    "on stderr.\n"
    "Exit status: 0 printed a result, 1 rejected problem, 2 usage error.";

// The JSON line of one problem (a result, or the error naming the field); false if rejected.
bool solve_to_json(const Request& req, int line, std::string* json, std::string* error) {
    const Result r = solve(req.problem, req.options);
    *error = non_finite_result(r);
    *json = error->empty() ? result_to_json(req, r, line) : error_to_json(*error, req.id, line);
    return error->empty();
}

// One output line per input line, in order: a blank or malformed line gets its error line.
// The answers are the program's output: one that did not reach stdout (a full disk, a closed
// pipe) is an error, not a success with nothing written.
// The same for a 3-D problem's fields.
bool solve3_to_json(const Json& fields, int line, std::string* json, std::string* error) {
    Request3 req;
    if (!request3_from_fields(fields, &req, error)) {
        *json = error_to_json(*error, req.id, line);
        return false;
    }
    const Result3 r = solve3(req.problem, req.options);
    *error = non_finite_result3(r);
    *json = error->empty() ? result3_to_json(req, r, line) : error_to_json(*error, req.id, line);
    return error->empty();
}

bool stdout_ok() {
    std::cout.flush();
    if (std::cout) return true;
    std::cerr << kProg << ": cannot write the result to stdout\n";
    return false;
}

int run_batch() {
    std::string line;
    int line_no = 0, rejected = 0;
    while (std::getline(std::cin, line)) {
        ++line_no;
        std::string error, json;
        Request req;
        Json fields;
        bool ok = fields_from_line(line, &fields, &error);
        if (ok && is_problem3(fields)) {
            ok = solve3_to_json(fields, line_no, &json, &error);
        } else if (ok && (ok = request_from_fields(fields, &req, &error))) {
            ok = solve_to_json(req, line_no, &json, &error);
        } else {
            json = error_to_json(error, req.id, line_no);
        }
        std::cout << json << '\n';
        if (!ok) {
            std::cerr << kProg << ": line " << line_no << ": " << error << '\n';
            ++rejected;
        }
    }
    if (!stdout_ok()) return 1;
    return rejected ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app(kDescription, kProg);
    wb::trial::set_help(app, kUsage, kFooter);
    // The options are the --batch fields ('_' -> '-'): their values are collected as text and
    // go through the same builder as a JSON line, so both are checked by one set of rules.
    const std::vector<FieldSpec>& specs = request_fields();
    std::vector<std::string> values(specs.size());
    std::vector<CLI::Option*> options;
    for (std::size_t i = 0; i < specs.size(); ++i) {
        std::string name = std::string("--") + specs[i].name;
        for (char& c : name) c = c == '_' ? '-' : c;
        options.push_back(app.add_option(name, values[i], specs[i].help)->type_name(specs[i].meta));
    }
    bool batch = false;
    app.add_flag("--batch", batch,
                 "read one JSON object per line on stdin (the same field names, with '_' for "
                 "'-'; numbers or arrays of numbers), write one line per input line");
    std::string problem3;
    CLI::Option* problem3_option = app.add_option(
        "--problem3", problem3,
        "one 3-D problem as a JSON object (normal, rho, kcd, ...; see the description)")
        ->type_name("JSON");
    wb::trial::parse_or_exit(app, argc, argv);
    if (problem3_option->count()) {
        if (batch) wb::trial::usage_error(kProg, "--problem3 and --batch exclude each other");
        for (const CLI::Option* o : options) {
            if (o->count()) wb::trial::usage_error(kProg, "--problem3 takes no 2-D problem options (" +
                                                              o->get_name() + " given)");
        }
        Json fields;
        std::string error, json;
        if (!fields_from_line(problem3, &fields, &error) || !is_problem3(fields)) {
            if (error.empty()) error = "normal: required (a 3-D problem's wall normal)";
            std::cerr << kProg << ": " << error << '\n';
            return 1;
        }
        if (!solve3_to_json(fields, 0, &json, &error)) {
            std::cerr << kProg << ": " << error << '\n';
            return 1;
        }
        std::cout << json << '\n';
        return stdout_ok() ? 0 : 1;
    }
    if (batch) {
        for (const CLI::Option* o : options) {
            if (o->count()) wb::trial::usage_error(kProg, "--batch takes no problem options (" +
                                                              o->get_name() + " given)");
        }
        return run_batch();
    }

    Json fields = Json::object();
    for (std::size_t i = 0; i < specs.size(); ++i) {
        if (options[i]->count() == 0) continue;
        const std::string& v = values[i];
        if (!specs[i].numbers) {
            fields[specs[i].name] = v;
            continue;
        }
        std::vector<double> list;
        std::string why;
        if (!wb::trial::parse_number_list(v, &list, &why)) {
            std::cerr << kProg << ": " << specs[i].name << ": " << why << '\n';
            return 1;
        }
        fields[specs[i].name] = list.size() == 1 ? Json(list[0]) : Json(list);
    }
    if (fields.empty()) {
        std::cerr << app.help();
        return 2;
    }
    Request req;
    std::string error, json;
    if (!request_from_fields(fields, &req, &error) || !solve_to_json(req, 0, &json, &error)) {
        std::cerr << kProg << ": " << error << '\n';
        return 1;
    }
    std::cout << json << '\n';
    return stdout_ok() ? 0 : 1;
}
