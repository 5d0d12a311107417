// planner_bench.cpp - in-process timing of the planner methods on a file of problems.
//
// Reads the planner-solve --batch format (one flat JSON problem per line), solves every problem
// with each requested method and prints one JSON line per problem:
//   {"id":..., "default":{...}, "paper":{...}, "reference":{...}}
// with status, feasible, cost, q, k_qi, evaluations and time_us per method. The time is
// Result::solve_time_us: steady_clock around the complete solve() call (validation, reach
// check, search, re-check), measured here in C++ so no process or JSON overhead is included.
// A warm-up pass over all problems (not printed) runs first so that page faults and cold caches
// of the first solves do not land in the tail. With --repeat N every timed method is solved N
// times in a row: time_us is the first of them, time_min_us the fastest; on a machine shared
// with other jobs the minimum separates the algorithm's cost from preemption by them.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "wb/planner/problem_io.hpp"
#include "wb/planner/solver.hpp"

using namespace wb::planner;

namespace {

const char kUsage[] = R"(usage: planner-bench [--problems FILE] [--methods default,paper,reference] [--warmup N] [--repeat N]

Solves every problem of FILE (default stdin; planner-solve --batch format) with each method and
prints one JSON line per problem with the per-method cost, feasibility and solve time [us].
)";

std::string method_json(const Result& r, double time_min_us) {
    JsonWriter w;
    w.begin_object();
    w.key("status").value(status_name(r.status));
    w.key("feasible").value(r.feasible);
    w.key("cost").value(r.cost);
    w.key("q").array(r.q.data(), 2);
    w.key("k_qi").array(r.k_qi.data(), 2);
    w.key("evaluations").value(r.evaluations);
    w.key("time_us").value(r.solve_time_us);
    w.key("time_min_us").value(time_min_us);
    w.end_object();
    return w.str();
}

}  // namespace

int main(int argc, char** argv) {
    std::string path, methods_arg = "default,paper,reference";
    int warmup = 1, repeat = 1;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help") {
            std::cout << kUsage;
            return 0;
        }
        if (i + 1 >= argc) {
            std::cerr << "planner-bench: " << a << " needs a value or is unknown\n" << kUsage;
            return 2;
        }
        if (a == "--problems") {
            path = argv[++i];
        } else if (a == "--methods") {
            methods_arg = argv[++i];
        } else if (a == "--warmup") {
            warmup = std::atoi(argv[++i]);
        } else if (a == "--repeat") {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else {
            std::cerr << "planner-bench: unknown option " << a << '\n' << kUsage;
            return 2;
        }
    }
    std::vector<Method> methods;
    std::stringstream ms(methods_arg);
    for (std::string name; std::getline(ms, name, ',');) {
        Method m;
        if (!method_from_name(name, &m)) {
            std::cerr << "planner-bench: unknown method " << name << '\n';
            return 2;
        }
        methods.push_back(m);
    }
    std::ifstream file;
    if (!path.empty()) {
        file.open(path);
        if (!file) {
            std::cerr << "planner-bench: cannot open " << path << '\n';
            return 2;
        }
    }
    std::istream& in = path.empty() ? std::cin : file;
    std::vector<Request> requests;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::string error;
        Request req;
        if (!request_from_line(line, &req, &error)) {
            std::cerr << "planner-bench: line " << n << ": " << error << '\n';
            return 1;
        }
        requests.push_back(req);
    }
    for (int w = 0; w < warmup; ++w) {
        for (const Request& req : requests) {
            for (Method m : methods) {
                if (m == Method::kReference) continue;  // slow and untimed
                SolveOptions o = req.options;
                o.method = m;
                (void)solve(req.problem, o);
            }
        }
    }
    for (const Request& req : requests) {
        JsonWriter w;
        w.begin_object();
        if (!req.id_json.empty()) w.key("id").raw(req.id_json);
        for (Method m : methods) {
            SolveOptions o = req.options;
            o.method = m;
            const Result r = solve(req.problem, o);
            double fastest = r.solve_time_us;
            for (int k = 1; k < repeat && m != Method::kReference; ++k) {
                fastest = std::min(fastest, solve(req.problem, o).solve_time_us);
            }
            w.key(method_name(m)).raw(method_json(r, fastest));
        }
        w.end_object();
        std::cout << w.str() << '\n';
    }
    return 0;
}
