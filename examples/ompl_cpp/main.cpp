// harp_ompl: OMPL's RRT-Connect plans a HARP's change of shape while it holds a load, with the
// C library harp_payload (harp_nlp's closed form) as the state validity checker. The C++ twin of
// examples/04_ompl_planner.py (its docstring explains the choices: the "vector" chart
// (a_i, b_i) = phi_i (cos theta_i, sin theta_i), the straight start, the planned goal, the margins).
//
//   harp_ompl PROBLEM.txt      (python examples/ompl_cpp/write_problem.py writes one)
//
// PROBLEM.txt: lines "key values...", '#' starts a comment. Keys (SI units; defaults: the paper's
// prototype, harp_robot_default): links, tendon_angles_deg, link_length, tendon_radius,
// channel_length, contact_radius, ring_radius, friction, link_mass, tendon_friction, com,
// tensions, direction, point, gravity, require_payload, margin, clearance, max_bend_deg,
// obstacle x y z R (repeatable), goal_phi, goal_theta (rad, links each), time, seed, range,
// resolution.
//
// Prints the path, one state per line: the C library's payload (N), then a_1..a_n b_1..b_n.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "harp_payload.h"
}

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Problem {
    harp_robot robot;
    harp_load load;
    std::vector<double> tensions, goal_phi, goal_theta;
    std::vector<std::array<double, 4>> obstacles;
    double require = 0, margin = 0.1, clearance = 1e-3, max_bend = 15.0 * M_PI / 180.0;
    double time = 5.0, range = 0.2, resolution = 0.002;
    unsigned seed = 1;
};

static bool fail(const std::string &why)
{
    std::cerr << "harp_ompl: " << why << "\n";
    return false;
}

static bool read_problem(const char *file, Problem &p)
{
    std::ifstream in(file);
    if (!in) return fail(std::string(file) + ": cannot read");
    std::map<std::string, std::vector<double>> kv;
    std::vector<std::array<double, 4>> obstacles;
    std::string line;
    while (std::getline(in, line)) {
        line = line.substr(0, line.find('#'));
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key)) continue;
        std::vector<double> v;
        std::string tok;
        while (ss >> tok) {
            char *end = nullptr;
            double x = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end) return fail(std::string(file) + ": " + key + ": not a number: " + tok);
            v.push_back(x);
        }
        if (key == "obstacle") {
            if (v.size() != 4) return fail(std::string(file) + ": obstacle: expected x y z R");
            obstacles.push_back({v[0], v[1], v[2], v[3]});
        } else {
            kv[key] = v;
        }
    }
    auto one = [&](const char *key, double &out) {
        auto it = kv.find(key);
        if (it == kv.end()) return true;
        if (it->second.size() != 1) return fail(std::string(file) + ": " + key + ": expected one number");
        out = it->second[0];
        kv.erase(it);
        return true;
    };
    auto many = [&](const char *key, double *out, size_t count) {
        auto it = kv.find(key);
        if (it == kv.end()) return true;
        if (it->second.size() != count)
            return fail(std::string(file) + ": " + key + ": expected " + std::to_string(count) + " numbers");
        std::copy(it->second.begin(), it->second.end(), out);
        kv.erase(it);
        return true;
    };
    double links = 20;
    if (!one("links", links)) return false;
    std::vector<double> angles = kv.count("tendon_angles_deg") ? kv["tendon_angles_deg"] : std::vector<double>{-90, 30, 150};
    kv.erase("tendon_angles_deg");
    if (!(links >= 1 && links <= HARP_MAX_LINKS && links == std::floor(links)))
        return fail(std::string(file) + ": links: a whole number in [1, 1000]");
    if (angles.size() < 3 || angles.size() > HARP_MAX_TENDONS)
        return fail(std::string(file) + ": tendon_angles_deg: 3 to 64 angles");
    harp_robot_default(&p.robot, (int)links, (int)angles.size());
    for (size_t k = 0; k < angles.size(); k++) p.robot.tendon_angles[k] = angles[k] * M_PI / 180.0;
    harp_load_default(&p.load);
    double bend_deg = 15.0;
    bool ok = one("link_length", p.robot.link_length) && one("tendon_radius", p.robot.tendon_radius) &&
              one("channel_length", p.robot.channel_length) && one("contact_radius", p.robot.contact_radius) &&
              one("ring_radius", p.robot.ring_radius) && one("friction", p.robot.friction) &&
              one("link_mass", p.robot.link_mass) && one("tendon_friction", p.robot.tendon_friction) &&
              many("com", p.robot.com, 3) && many("direction", p.load.direction, 3) &&
              many("point", p.load.point, 3) && many("gravity", p.load.gravity, 3) &&
              one("require_payload", p.require) && one("margin", p.margin) && one("clearance", p.clearance) &&
              one("max_bend_deg", bend_deg) && one("time", p.time) && one("range", p.range) &&
              one("resolution", p.resolution);
    if (!ok) return false;
    if (!kv.count("com")) p.robot.com[0] = -p.robot.link_length / 2;
    double seed = 1;
    if (!one("seed", seed)) return false;
    p.seed = (unsigned)seed;
    p.max_bend = bend_deg * M_PI / 180.0;
    p.tensions = kv["tensions"];
    p.goal_phi = kv["goal_phi"];
    p.goal_theta = kv["goal_theta"];
    kv.erase("tensions"); kv.erase("goal_phi"); kv.erase("goal_theta");
    for (auto &rest : kv) return fail(std::string(file) + ": unknown key " + rest.first);
    const size_t n = p.robot.links;
    if (p.tensions.size() != angles.size()) return fail(std::string(file) + ": tensions: one per tendon");
    if (p.goal_phi.size() != n || p.goal_theta.size() != n)
        return fail(std::string(file) + ": goal_phi, goal_theta: one per link");
    int rc = harp_check(&p.robot, &p.load);
    if (rc) return fail(std::string(file) + ": " + harp_strerror(rc));
    if (!(p.require >= 0 && p.margin >= 0 && p.clearance >= 0 && p.max_bend > 0 && p.time > 0 && p.range > 0 &&
          p.resolution > 0))
        return fail(std::string(file) + ": require_payload, margin, clearance >= 0; max_bend_deg, time, range, resolution > 0");
    p.obstacles = obstacles;
    return true;
}

// The validity check: every joint within the limit, every link (the capsule of radius r_o about
// O_{i-1} O_i) at least `clearance` from every obstacle, and the payload at least
// (1 + margin) require_payload. Thread-safe: all state is on the stack.
struct Checker {
    const Problem &p;
    mutable long calls = 0;

    double payload(const double *a, const double *b, bool *within = nullptr) const
    {
        const int n = p.robot.links;
        std::vector<double> phi(n), theta(n), O(3 * (n + 1));
        bool ok = true;
        for (int i = 0; i < n; i++) {
            phi[i] = std::hypot(a[i], b[i]);
            theta[i] = std::atan2(b[i], a[i]);
            ok = ok && phi[i] <= p.max_bend;
        }
        if (within) *within = ok;
        if (!p.obstacles.empty()) {
            harp_link_origins(&p.robot, phi.data(), theta.data(), O.data());
            for (int i = 0; i < n; i++) {
                const double *s = &O[3 * i], *e = &O[3 * i + 3];
                double ab[3] = {e[0] - s[0], e[1] - s[1], e[2] - s[2]}, abab = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
                for (const auto &o : p.obstacles) {
                    double t = ((o[0] - s[0]) * ab[0] + (o[1] - s[1]) * ab[1] + (o[2] - s[2]) * ab[2]) / std::max(abab, 1e-300);
                    t = std::min(1.0, std::max(0.0, t));
                    double d[3] = {o[0] - s[0] - t * ab[0], o[1] - s[1] - t * ab[1], o[2] - s[2] - t * ab[2]};
                    double gap = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - o[3] - p.robot.contact_radius;
                    if (gap < p.clearance) return -1.0;          // touches: not valid
                }
            }
        }
        harp_result out = {};
        int rc = harp_payload(&p.robot, &p.load, phi.data(), theta.data(), p.tensions.data(), &out);
        return rc == 0 ? out.payload : -1.0;
    }

    bool operator()(const ob::State *state) const
    {
        calls++;
        const double *q = state->as<ob::RealVectorStateSpace::StateType>()->values;
        bool within;
        double pay = payload(q, q + p.robot.links, &within);
        return within && pay >= (1 + p.margin) * p.require;
    }
};

int main(int argc, char **argv)
{
    if (argc != 2) {
        std::cerr << "usage: harp_ompl PROBLEM.txt\n";
        return 2;
    }
    Problem p;
    if (!read_problem(argv[1], p)) return 2;
    const int n = p.robot.links;
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(p.seed);
    auto space = std::make_shared<ob::RealVectorStateSpace>(2 * n);
    ob::RealVectorBounds bounds(2 * n);
    bounds.setLow(-p.max_bend);
    bounds.setHigh(p.max_bend);
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    Checker checker{p};
    ss.setStateValidityChecker([&checker](const ob::State *s) { return checker(s); });
    auto si = ss.getSpaceInformation();
    si->setStateValidityCheckingResolution(p.resolution);
    ob::ScopedState<> start(space), goal(space);
    for (int i = 0; i < n; i++) {
        start[i] = start[n + i] = 0.0;
        goal[i] = p.goal_phi[i] * std::cos(p.goal_theta[i]);
        goal[n + i] = p.goal_phi[i] * std::sin(p.goal_theta[i]);
    }
    if (!checker(start.get()) || !checker(goal.get())) {
        std::cerr << "harp_ompl: the start or the goal is not valid\n";
        return 1;
    }
    ss.setStartAndGoalStates(start, goal);
    auto planner = std::make_shared<og::RRTConnect>(si);
    planner->setRange(p.range);
    ss.setPlanner(planner);
    auto t0 = std::chrono::steady_clock::now();
    ob::PlannerStatus status = ss.solve(p.time);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bool exact = status && ss.haveExactSolutionPath();
    std::printf("# RRT-Connect: %s in %.3f s, %ld validity checks (%.2f us each, OMPL included)\n",
                status.asString().c_str(), seconds, checker.calls, 1e6 * seconds / std::max(checker.calls, 1L));
    if (!exact) return 1;
    ss.simplifySolution();
    og::PathGeometric &path = ss.getSolutionPath();
    std::printf("path %zu states, %d links: payload_N a_1..a_n b_1..b_n\n", path.getStateCount(), n);
    for (size_t k = 0; k < path.getStateCount(); k++) {
        const double *q = path.getState(k)->as<ob::RealVectorStateSpace::StateType>()->values;
        std::printf("%.17g", checker.payload(q, q + n));
        for (int i = 0; i < 2 * n; i++) std::printf(" %.17g", q[i]);
        std::printf("\n");
    }
    return 0;
}
