// Side-by-side peer comparison of slot-problem solvers, in ONE run
// on the SAME slot problems:
//
//   sca_proximal  bisac's SCA, proximal surrogate (the default ScaOptions)
//   sca_letter    bisac's SCA, the letter's linear surrogate
//   slsqp         NLopt SLSQP on the nonconvex problem (bench/slsqp_peer.h)
//   cvxopt_sca    the letter's route, one cvxopt conic program (S-procedure
//                 LMI) per SCA step (bench/cvxopt_sca_peer.py, a child process)
//   reference     exhaustive search (core/reference_solver.h): the certified
//                 optimum every CRB ratio is taken against
//
// The problems are drawn from seeded episodes of the default scenario
// (bench/slot_problem_set.h) and written to --problems (JSON) first; the
// Python peer reads that file. Solvers are interleaved per problem: problem
// i is solved by every solver in turn (order rotated per problem and
// repeat), --repeats times, and the median time is kept, so machine load
// affects all alike. Every returned point is scored here, by one
// SlotEvaluator: CRB at u_hat and violations of the ORIGINAL constraints.
//
// Writes --csv (one row per solver x problem) and --md (the tables).
//
// Main, read top-down:
//   DrawProblems, WriteProblems   the problem set, and the file all solvers read
//   ReconstructionError           the episode's optimizer re-solves them
//   Solvers                       every solver built once (the Python peer started)
//   SolveAll                      interleaved solves (SolveWith -> SolveSca,
//                                 SolveSlsqp, SolveReference, SolveCvxopt;
//                                 RecordRepeat keeps point and times)
//   Score                         CRB, ratio to the reference, violations
//   WriteCsv                      --csv
//   WriteMarkdown                 --md: header, group tables, class times,
//                                 speed ratios, aim checks, problems above the
//                                 reference or without a feasible point,
//                                 settings, footer
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/slot_problem_set.h"
#include "bench/slsqp_peer.h"
#include "core/reference_solver.h"
#include "core/sca_optimizer.h"
#include "core/scenario.h"
#include "core/slot_problem.h"

namespace bisac::bench {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

// ---------------------------------------------------------------------------
// The Python peer as a child process: "solve i" on its stdin, one JSON line
// back on its stdout.
class PythonPeer {
 public:
  PythonPeer(const std::string& python, const std::string& script,
             const std::string& problems) {
    int to_child[2], from_child[2];
    if (pipe(to_child) != 0 || pipe(from_child) != 0) {
      throw std::runtime_error("pipe failed");
    }
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      dup2(to_child[0], 0);
      dup2(from_child[1], 1);
      close(to_child[0]); close(to_child[1]);
      close(from_child[0]); close(from_child[1]);
      execl(python.c_str(), python.c_str(), script.c_str(), problems.c_str(),
            "--serve", static_cast<char*>(nullptr));
      std::perror("execl python");
      _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    out_ = fdopen(to_child[1], "w");
    in_ = fdopen(from_child[0], "r");
    ready_ = ReadLine();
    if (!ready_.value("ready", false)) {
      throw std::runtime_error("python peer did not start: " + ready_.dump());
    }
  }
  ~PythonPeer() {
    if (out_ != nullptr) {
      std::fputs("quit\n", out_);
      std::fclose(out_);
    }
    if (in_ != nullptr) std::fclose(in_);
    if (pid_ > 0) waitpid(pid_, nullptr, 0);
  }
  const json& ready() const { return ready_; }

  json Solve(std::size_t index) {
    std::fprintf(out_, "solve %zu\n", index);
    std::fflush(out_);
    return ReadLine();
  }

 private:
  json ReadLine() {
    std::string line;
    int c;
    while ((c = std::fgetc(in_)) != EOF && c != '\n') line.push_back(static_cast<char>(c));
    if (line.empty()) throw std::runtime_error("python peer closed its output");
    return json::parse(line);
  }
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  FILE* in_ = nullptr;
  json ready_;
};

// ---------------------------------------------------------------------------
enum SolverId { kScaProximal, kScaLetter, kSlsqp, kCvxopt, kReference, kNumSolvers };
const std::array<const char*, kNumSolvers> kSolverName = {
    "sca_proximal", "sca_letter", "slsqp", "cvxopt_sca", "reference"};
const std::array<const char*, kNumSolvers> kSolverLabel = {
    "bisac SCA (Ceres), proximal", "bisac SCA (Ceres), letter surrogate",
    "NLopt SLSQP (nonconvex, C++)", "letter's route: SCA + cvxopt conic/LMI (Python)",
    "reference exhaustive search"};

// One solver's outcome on one problem.
struct Outcome {
  UavPair q{Vec2::Zero(), Vec2::Zero()};
  std::vector<double> times_us;
  int iterations = 0;       // SCA iterations / SLSQP evaluations / ref evaluations
  int subproblems = 0;      // subproblem solves (SCA: KKT systems; cvxopt: conelp)
  double inner_us = 0.0;    // cvxopt: median conelp time per subproblem
  bool reported_failure = false;
  std::string status;
  // Scored:
  double crb_m2 = 0.0;
  double ratio = 0.0;       // crb / reference crb (NaN when no reference)
  double max_violation_m = 0.0;
  bool feasible = false;    // original constraints, kSlotFeasibilityRelTol
  bool consistent = true;   // the same point on every repeat
  double repeat_dev_m = 0.0;  // largest |q - q(first repeat)| over repeats [m]
};

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Nearest-rank percentile.
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t rank =
      static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

std::string TimeStr(double us) {
  if (!std::isfinite(us)) return "-";
  if (us >= 1e5) return Fmt("%.0f ms", us / 1e3);
  if (us >= 1e4) return Fmt("%.1f ms", us / 1e3);
  if (us >= 1e3) return Fmt("%.2f ms", us / 1e3);
  if (us >= 100) return Fmt("%.0f us", us);
  return Fmt("%.1f us", us);
}

std::string Shell(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof(buf), p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string LoadAvg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Args {
  std::string problems = "results/bench/slot_problems.json";
  std::string csv = "results/bench/peers.csv";
  std::string md = "results/bench/peers.md";
  std::string python = "/usr/bin/python3";
  std::string script = "bench/cvxopt_sca_peer.py";
  std::string command;
  std::string commit;
  int repeats = 5;
  int limit = -1;
  // The cvxopt peer and the reference solve on the first repeat only: the
  // later repeats time the C++ solvers without a 0.1-1 s Python or
  // exhaustive-search solve (and its cache footprint) between them.
  bool peers_once = false;
};

bool ParseArgs(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto val = [&](const char* key, std::string* out) {
      const std::string k = std::string(key) + "=";
      if (s.rfind(k, 0) == 0) { *out = s.substr(k.size()); return true; }
      return false;
    };
    std::string v;
    if (val("--problems", &a->problems) || val("--csv", &a->csv) || val("--md", &a->md) ||
        val("--python", &a->python) || val("--script", &a->script) ||
        val("--command", &a->command) || val("--commit", &a->commit)) {
      continue;
    }
    if (val("--repeats", &v)) { a->repeats = std::stoi(v); continue; }
    if (val("--limit", &v)) { a->limit = std::stoi(v); continue; }
    if (s == "--peers-once") { a->peers_once = true; continue; }
    std::cerr << "unknown argument " << s << "\n"
              << "usage: peer_comparison [--problems=F.json] [--csv=F] [--md=F] "
                 "[--python=PY] [--script=cvxopt_sca_peer.py] [--repeats=N] "
                 "[--limit=N] [--peers-once] [--command=TEXT] [--commit=HASH]\n";
    return false;
  }
  return a->repeats >= 1;
}

// ---------------------------------------------------------------------------
// The run, step by step (Main below calls them in this order).

using Outcomes = std::vector<std::array<Outcome, kNumSolvers>>;

// Step 1: the problem set, drawn from the seeded episodes and cut to --limit.
std::vector<DrawnProblem> DrawProblems(const Scenario& scenario, const DrawSpec& spec,
                                       int limit) {
  std::vector<DrawnProblem> problems = DrawSlotProblems(scenario, spec);
  if (limit >= 0 && static_cast<std::size_t>(limit) < problems.size()) {
    problems.resize(static_cast<std::size_t>(limit));
  }
  return problems;
}

// Step 2: the problems as JSON, the file every solver (the Python peer too) reads.
bool WriteProblems(const std::string& path, const Scenario& scenario,
                   const std::vector<DrawnProblem>& problems) {
  std::ofstream f(path);
  f << ToJson(scenario, problems).dump(1) << "\n";
  if (!f) {
    std::cerr << "cannot write " << path << "\n";
    return false;
  }
  std::cerr << "peer_comparison: " << problems.size() << " slot problems -> " << path << "\n";
  return true;
}

// Step 3: the episode's own optimizer must reproduce the episode's positions
// from the reconstructed problems (checks the reconstruction). Largest
// position error [m].
double ReconstructionError(const Scenario& scenario, const std::vector<DrawnProblem>& problems) {
  const ScaOptimizer episode_opt(scenario, ScaOptions::FromScenario(scenario));
  double reconstruction_err = 0.0;
  for (const DrawnProblem& d : problems) {
    ScaSummary sum;
    const UavPair q = episode_opt.Solve(d.problem, &sum);
    reconstruction_err = std::max(
        {reconstruction_err, (q.q1 - d.episode_q.q1).norm(), (q.q2 - d.episode_q.q2).norm()});
  }
  return reconstruction_err;
}

ScaOptions WithSurrogate(const Scenario& scenario, ScaSurrogate surrogate) {
  ScaOptions options = ScaOptions::FromScenario(scenario);
  options.surrogate = surrogate;
  return options;
}

// Step 4: every solver, built once (the Python peer started last, once the
// problem file is written).
struct Solvers {
  Solvers(const Scenario& scenario, const Args& args)
      : prox_opt(WithSurrogate(scenario, ScaSurrogate::kProximal)),
        sca_prox(scenario, prox_opt),
        sca_letter(scenario, WithSurrogate(scenario, ScaSurrogate::kLetter)),
        slsqp(scenario),
        reference(scenario),
        python(args.python, args.script, args.problems) {}

  ScaOptions prox_opt;
  ScaOptimizer sca_prox;
  ScaOptimizer sca_letter;
  SlsqpPeer slsqp;
  ReferenceSolver reference;
  PythonPeer python;
};

// One solve: the point returned and its time [us].
struct Timed {
  UavPair q;
  double us = 0.0;
};

double MicrosecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

Timed SolveSca(const ScaOptimizer& opt, const SlotProblem& p, Outcome* o) {
  ScaSummary sum;
  const auto t0 = Clock::now();
  Timed t{opt.Solve(p, &sum), 0.0};
  t.us = MicrosecondsSince(t0);
  o->iterations = sum.iterations;
  o->subproblems = sum.subproblem_solves;
  o->reported_failure = sum.termination == ScaTermination::kInfeasible ||
                        sum.termination == ScaTermination::kInvalidInput;
  o->status = std::string(ToString(sum.termination));
  if (sum.starts > 1) o->status += " starts=" + std::to_string(sum.starts);
  return t;
}

Timed SolveSlsqp(const SlsqpPeer& slsqp, const SlotProblem& p, Outcome* o) {
  const auto t0 = Clock::now();
  const SlsqpResult r = slsqp.Solve(p);
  const double us = MicrosecondsSince(t0);
  o->iterations = r.evaluations;
  o->reported_failure = r.failed;
  o->status = r.result;
  return {r.q, us};
}

Timed SolveReference(const ReferenceSolver& reference, const SlotProblem& p, Outcome* o) {
  const ReferenceResult r = reference.Solve(p);
  o->iterations = static_cast<int>(std::min<long long>(r.evaluations, 2000000000LL));
  o->reported_failure = !r.found;
  o->status = r.found ? "found" : "no feasible point";
  return {r.q, r.solve_time_us};
}

// The Python peer times itself (its whole SCA loop, IPC excluded).
Timed SolveCvxopt(PythonPeer& python, std::size_t i, Outcome* o) {
  const json r = python.Solve(i);
  Timed t;
  t.us = r.at("time_us").get<double>();
  t.q.q1 = Vec2(r.at("q1")[0].get<double>(), r.at("q1")[1].get<double>());
  t.q.q2 = Vec2(r.at("q2")[0].get<double>(), r.at("q2")[1].get<double>());
  o->iterations = r.at("iterations").get<int>();
  o->subproblems = r.at("subproblems").get<int>();
  o->inner_us = r.at("conelp_us_median").get<double>();
  o->status = r.at("status").get<std::string>();
  o->reported_failure = o->status != "ok";
  return t;
}

Timed SolveWith(int s, Solvers& solvers, const SlotProblem& p, std::size_t i, Outcome* o) {
  switch (s) {
    case kScaProximal: return SolveSca(solvers.sca_prox, p, o);
    case kScaLetter: return SolveSca(solvers.sca_letter, p, o);
    case kSlsqp: return SolveSlsqp(solvers.slsqp, p, o);
    case kReference: return SolveReference(solvers.reference, p, o);
    default: return SolveCvxopt(solvers.python, i, o);
  }
}

// Keeps the first repeat's point and every repeat's time; a later repeat
// returning another point marks the solver inconsistent on this problem.
void RecordRepeat(int rep, const Timed& t, Outcome* o) {
  const UavPair& q = t.q;
  if (rep == 0) {
    o->q = q;
  } else if (!(o->q.q1 == q.q1 && o->q.q2 == q.q2)) {
    o->consistent = false;
    o->repeat_dev_m =
        std::max({o->repeat_dev_m, (q.q1 - o->q.q1).norm(), (q.q2 - o->q.q2).norm()});
  }
  o->times_us.push_back(t.us);
}

// Step 5: problem i by every solver in turn, the order rotated per problem
// and repeat, --repeats times (so machine load affects all alike).
Outcomes SolveAll(const std::vector<DrawnProblem>& problems, const Args& args,
                  Solvers& solvers) {
  const std::size_t np = problems.size();
  Outcomes out(np);
  for (std::size_t i = 0; i < np; ++i) {
    for (int rep = 0; rep < args.repeats; ++rep) {
      for (int k = 0; k < kNumSolvers; ++k) {
        const int s = static_cast<int>((k + i + static_cast<std::size_t>(rep)) % kNumSolvers);
        if (args.peers_once && rep > 0 && (s == kCvxopt || s == kReference)) continue;
        RecordRepeat(rep, SolveWith(s, solvers, problems[i].problem, i, &out[i][s]),
                     &out[i][s]);
      }
    }
    if ((i + 1) % 20 == 0 || i + 1 == np) {
      std::cerr << "  solved " << (i + 1) << "/" << np << "\n";
    }
  }
  return out;
}

// Step 6: every returned point scored by one SlotEvaluator: CRB, its ratio
// to the reference's, violations of the ORIGINAL constraints.
void Score(const Scenario& scenario, const std::vector<DrawnProblem>& problems, Outcomes* out) {
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const SlotEvaluator ev(scenario, problems[i].problem);
    const Outcome& ref = (*out)[i][kReference];
    const bool ref_found = !ref.reported_failure;
    const double crb_ref = ref_found ? ev.Crb(ref.q) : std::nan("");
    for (int s = 0; s < kNumSolvers; ++s) {
      Outcome& o = (*out)[i][s];
      o.crb_m2 = ev.Crb(o.q);
      o.ratio = ref_found ? o.crb_m2 / crb_ref : std::nan("");
      o.max_violation_m = ev.Violations(o.q).MaxViolation_m();
      o.feasible = ev.IsFeasible(o.q);
    }
  }
}

double MinTime(const Outcome& o) {
  return *std::min_element(o.times_us.begin(), o.times_us.end());
}

double MaxTime(const Outcome& o) {
  return *std::max_element(o.times_us.begin(), o.times_us.end());
}

// Step 7: --csv, one row per solver x problem.
void WriteCsv(const std::string& path, const std::vector<DrawnProblem>& problems,
              const Outcomes& out) {
  std::ofstream f(path);
  f << "solver,problem,scheme,gamma,seed,trial,slot,move_uav2,time_us_median,"
       "time_us_min,time_us_max,repeats,crb_m2,crb_ref_m2,crb_ratio,"
       "max_violation_m,feasible,reference_found,iterations,subproblems,"
       "inner_us_median,reported_failure,consistent,repeat_dev_m,status\n";
  f.precision(10);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    const DrawnProblem& d = problems[i];
    const Outcome& ref = out[i][kReference];
    for (int s = 0; s < kNumSolvers; ++s) {
      const Outcome& o = out[i][s];
      f << kSolverName[s] << ',' << i << ',' << d.scheme << ',' << d.gamma << ','
        << d.seed << ',' << d.trial << ',' << d.slot << ','
        << (d.problem.move_uav2 ? 1 : 0) << ',' << Median(o.times_us) << ','
        << MinTime(o) << ',' << MaxTime(o) << ','
        << o.times_us.size() << ',' << o.crb_m2 << ','
        << (ref.reported_failure ? std::nan("") : ref.crb_m2) << ',' << o.ratio << ','
        << o.max_violation_m << ',' << (o.feasible ? 1 : 0) << ','
        << (ref.reported_failure ? 0 : 1) << ',' << o.iterations << ','
        << o.subproblems << ',' << o.inner_us << ',' << (o.reported_failure ? 1 : 0)
        << ',' << (o.consistent ? 1 : 0) << ',' << o.repeat_dev_m << ",\"" << o.status
        << "\"\n";
    }
  }
}

// Step 8: the problems grouped for the tables.
struct Group {
  std::string name;
  std::vector<std::size_t> idx;
};

struct Grouping {
  // maneuverable, semi-dynamic, all (the tables' order).
  std::vector<Group> groups = {{"maneuverable (4 variables)", {}},
                               {"semi_dynamic f1/f2 (2 variables)", {}},
                               {"all", {}}};
  std::map<std::string, std::vector<std::size_t>> by_gamma_class;
  int unreachable = 0;  // problems where the reference found no feasible point
};

Grouping GroupProblems(const std::vector<DrawnProblem>& problems, const Outcomes& out) {
  Grouping g;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    (problems[i].problem.move_uav2 ? g.groups[0] : g.groups[1]).idx.push_back(i);
    g.groups[2].idx.push_back(i);
    g.by_gamma_class[(problems[i].problem.move_uav2 ? std::string("maneuverable")
                                                    : std::string("semi_dynamic")) +
                     ", gamma_c " + problems[i].gamma]
        .push_back(i);
    if (out[i][kReference].reported_failure) ++g.unreachable;
  }
  return g;
}

// What the Markdown header reports about the run besides the outcomes.
struct RunFacts {
  const Args& args;
  const DrawSpec& spec;
  std::string load_start;     // /proc/loadavg at the start
  double reconstruction_err;  // [m]
  Clock::time_point wall0;    // the start
};

// Step 9, the Markdown: the header (machine, problems, method, scoring).
void WriteHeader(std::ostream& md, const RunFacts& run, const Grouping& g, std::size_t np) {
  const Args& args = run.args;
  md << "# Slot-problem solvers side by side (issue 5)\n\n";
  md << "Generated by `" << (args.command.empty() ? "build-h4/bench/peer_comparison" : args.command)
     << "` at git commit `" << args.commit << "`.\n\n";
  md << "- Machine: " << Shell("uname -srm") << "; CPU: "
     << Shell("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'")
     << "; " << Shell("nproc") << " cores, shared with other work (load average "
     << run.load_start << " at start, " << LoadAvg() << " at end).\n";
  md << "- Problems: " << np << " slot problems (" << g.groups[0].idx.size()
     << " maneuverable, " << g.groups[1].idx.size()
     << " semi-dynamic) from seeded closed-loop episodes of the default scenario "
        "(seed " << run.spec.seed << "; gamma_c off and 25 dB; semi_dynamic_f1 trial 0, "
        "semi_dynamic_f2 trial 1, maneuverable trials 0-1; slots 2-30), written to `"
     << args.problems << "` and read by every solver. Reconstruction check: the "
        "episode's optimizer re-solving them reproduces the episode's positions to "
     << Fmt("%.1e", run.reconstruction_err) << " m.\n";
  md << "- Interleaved: each problem is solved by every solver in turn (order rotated), "
     << args.repeats << " times; per problem the median of the " << args.repeats
     << " times is kept"
     << (args.peers_once ? " (--peers-once: cvxopt_sca and reference on the first repeat only, "
                           "so the later repeats time the C++ solvers back to back)"
                         : "")
     << "; the table gives the median, 90th and 99th percentile over problems. "
        "Wall time per slot problem, single thread, set-up included (the C++ solvers "
        "are timed around the call; the Python peer times its whole SCA loop with "
        "time.perf_counter, IPC excluded).\n";
  md << "- CRB ratio: CRB at the solver's point over the reference optimum, over the "
     << (np - g.unreachable) << " problems where the reference found a feasible point"
     << (g.unreachable ? " (" + std::to_string(g.unreachable) + " with none are listed apart)"
                       : "")
     << ". Violation: largest violation of the ORIGINAL constraints (mobility, "
        "separation, robust-SNR distance) in metres, max over problems; `infeasible` counts "
        "points failing them at the contract's relative tolerance 1e-9. `failures`: the "
        "solver itself reported failure (SCA: infeasible/invalid; SLSQP: NLopt failure "
        "code other than roundoff_limited; cvxopt: a subproblem not 'optimal'; reference: "
        "no feasible point).\n\n";
}

// One solver's row of a group table: times, CRB ratios, violations, counts.
void WriteSolverRow(std::ostream& md, const Outcomes& out, const std::vector<std::size_t>& idx,
                    int s) {
  std::vector<double> t, tmin, ratio, iters;
  double viol = 0.0;
  int infeasible = 0, failures = 0, off = 0;
  for (std::size_t i : idx) {
    const Outcome& o = out[i][s];
    t.push_back(Median(o.times_us));
    tmin.push_back(MinTime(o));
    iters.push_back(o.iterations);
    if (o.reported_failure) ++failures;
    if (out[i][kReference].reported_failure) continue;
    ratio.push_back(o.ratio);
    if (!(o.ratio <= 1.001)) ++off;
    viol = std::max(viol, o.max_violation_m);
    if (!o.feasible) ++infeasible;
  }
  double worst = 0.0;
  for (double r : ratio) worst = std::isnan(r) ? r : std::max(worst, r);
  md << "| " << kSolverName[s] << " | " << TimeStr(Median(t)) << " | "
     << TimeStr(Percentile(t, 90)) << " | " << TimeStr(Percentile(t, 99)) << " | "
     << TimeStr(Median(tmin)) << " | "
     << Fmt("%.6f", Median(ratio)) << " | "
     << Fmt("%.6f", worst) << " | " << off << " | " << Fmt("%.1e", viol) << " | "
     << infeasible << " | " << failures << " | ";
  if (s == kSlsqp) md << Fmt("%.0f", Median(iters)) << " evals";
  else if (s == kReference) md << Fmt("%.3g", Median(iters)) << " CRB evals";
  else md << Fmt("%.0f", Median(iters));
  md << " |\n";
}

// The table per group (maneuverable, semi-dynamic, all).
void WriteGroupTables(std::ostream& md, const Outcomes& out, const Grouping& g) {
  for (const Group& group : g.groups) {
    if (group.idx.empty()) continue;
    md << "## " << group.name << ": " << group.idx.size() << " problems\n\n";
    md << "| solver | median time/slot | p90 time/slot | p99 time/slot | median of fastest repeat "
          "| CRB ratio median | CRB ratio worst | > 1.001 | max violation [m] | infeasible "
          "| failures | iterations (median) |\n";
    md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (int s = 0; s < kNumSolvers; ++s) WriteSolverRow(md, out, group.idx, s);
    md << "\n";
  }
}

// Median time per slot by class and gamma_c, with cvxopt's inner times.
void WriteClassTimes(std::ostream& md, const Outcomes& out, const Grouping& g) {
  md << "## Median time per slot by class and gamma_c\n\n| class | n |";
  for (int s = 0; s < kNumSolvers; ++s) md << ' ' << kSolverName[s] << " |";
  md << " cvxopt conelp per subproblem (median) | cvxopt subproblems/slot (median) |\n|---|---:|";
  for (int s = 0; s < kNumSolvers; ++s) md << "---:|";
  md << "---:|---:|\n";
  for (const auto& [name, idx] : g.by_gamma_class) {
    md << "| " << name << " | " << idx.size() << " |";
    for (int s = 0; s < kNumSolvers; ++s) {
      std::vector<double> t;
      for (std::size_t i : idx) t.push_back(Median(out[i][s].times_us));
      md << ' ' << TimeStr(Median(t)) << " |";
    }
    std::vector<double> inner, subs;
    for (std::size_t i : idx) {
      if (out[i][kCvxopt].subproblems > 0) inner.push_back(out[i][kCvxopt].inner_us);
      subs.push_back(out[i][kCvxopt].subproblems);
    }
    md << ' ' << TimeStr(Median(inner)) << " | " << Fmt("%.0f", Median(subs)) << " |\n";
  }
  md << "\n";
}

// Speed ratios on maneuverable problems (per-problem ratio of medians).
void WriteSpeedRatios(std::ostream& md, const Outcomes& out, const Group& maneuverable) {
  std::vector<double> vs_slsqp, vs_cvx;
  for (std::size_t i : maneuverable.idx) {
    const double t = Median(out[i][kScaProximal].times_us);
    vs_slsqp.push_back(t / Median(out[i][kSlsqp].times_us));
    vs_cvx.push_back(Median(out[i][kCvxopt].times_us) / t);
  }
  md << "Maneuverable slots, per-problem time ratios: sca_proximal / slsqp median "
     << Fmt("%.2f", Median(vs_slsqp)) << " (p90 " << Fmt("%.2f", Percentile(vs_slsqp, 90))
     << "); cvxopt_sca / sca_proximal median " << Fmt("%.0f", Median(vs_cvx))
     << " (p10 " << Fmt("%.0f", Percentile(vs_cvx, 10)) << ").\n\n";
}

// The comparison's aims, checked on the maneuverable problems: no slower
// than SLSQP, within 0.1 % of the reference, hundreds of times faster than
// the letter's route.
void WriteAimCheck(std::ostream& md, const Outcomes& out, const Group& maneuverable) {
  std::vector<double> t_sca, t_slsqp, t_cvx, t_sca_min, t_slsqp_min;
  int within = 0, n_ref = 0;
  for (std::size_t i : maneuverable.idx) {
    const auto& o = out[i];
    t_sca.push_back(Median(o[kScaProximal].times_us));
    t_slsqp.push_back(Median(o[kSlsqp].times_us));
    t_cvx.push_back(Median(o[kCvxopt].times_us));
    t_sca_min.push_back(MinTime(o[kScaProximal]));
    t_slsqp_min.push_back(MinTime(o[kSlsqp]));
    if (o[kReference].reported_failure) continue;
    ++n_ref;
    within += o[kScaProximal].ratio <= 1.001 && o[kScaProximal].feasible ? 1 : 0;
  }
  const double ms = Median(t_sca), mq = Median(t_slsqp), mc = Median(t_cvx);
  md << "## Aim check (maneuverable slots, sca_proximal)\n\n";
  md << "- Time no more than SLSQP: " << (ms <= mq ? "**met**" : "**not met**") << " (median "
     << TimeStr(ms) << " vs " << TimeStr(mq) << ", " << Fmt("%.2f", ms / mq)
     << "x; fastest-repeat medians " << TimeStr(Median(t_sca_min)) << " vs "
     << TimeStr(Median(t_slsqp_min)) << ").\n";
  md << "- CRB within 0.1 % of the reference optimum (and feasible): " << within << " of "
     << n_ref << " problems" << (within == n_ref ? " (**met**)" : " (**not met**)") << ".\n";
  md << "- Hundreds of times faster than the letter's route: median cvxopt_sca / sca_proximal = "
     << Fmt("%.0f", mc / ms) << "x" << (mc / ms >= 100 ? " (**met**)" : " (**not met**)")
     << ".\n\n";
}

// The SCA's speed aims per class: its median at most a fifth of SLSQP's,
// its 99th percentile at most SLSQP's median (same run).
void WriteSpeedAims(std::ostream& md, const Outcomes& out, const Grouping& g) {
  md << "## Speed aims of issue 11 (sca_proximal against slsqp, this run)\n\n"
        "| class | sca median | sca p99 | slsqp median | slsqp p99 | median ratio | "
        "median <= slsqp/5 | p99 <= slsqp median |\n|---|---:|---:|---:|---:|---:|---|---|\n";
  for (int k = 0; k < 2; ++k) {
    std::vector<double> t_sca, t_slsqp;
    for (std::size_t i : g.groups[k].idx) {
      t_sca.push_back(Median(out[i][kScaProximal].times_us));
      t_slsqp.push_back(Median(out[i][kSlsqp].times_us));
    }
    if (t_sca.empty()) continue;
    const double ms = Median(t_sca), ps = Percentile(t_sca, 99);
    const double mq = Median(t_slsqp), pq = Percentile(t_slsqp, 99);
    md << "| " << g.groups[k].name << " | " << TimeStr(ms) << " | " << TimeStr(ps) << " | "
       << TimeStr(mq) << " | " << TimeStr(pq) << " | " << Fmt("%.2f", ms / mq) << " | "
       << (ms <= 0.2 * mq ? "**met**" : "**not met**") << " | "
       << (ps <= mq ? "**met**" : "**not met**") << " |\n";
  }
  md << "\n";
}

// Problems where a solver is > 0.1 % above the reference.
void WriteAboveReference(std::ostream& md, const std::vector<DrawnProblem>& problems,
                         const Outcomes& out) {
  md << "## Problems more than 0.1 % above the reference optimum\n\n";
  bool any = false;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (out[i][kReference].reported_failure) continue;
    for (int s = 0; s < kNumSolvers; ++s) {
      const Outcome& o = out[i][s];
      if (s == kReference || o.ratio <= 1.001) continue;
      if (!any) {
        md << "| solver | problem | scheme | gamma_c | trial | slot | CRB ratio | feasible | status |\n"
              "|---|---:|---|---|---:|---:|---:|---|---|\n";
        any = true;
      }
      md << "| " << kSolverName[s] << " | " << i << " | " << problems[i].scheme << " | "
         << problems[i].gamma << " | " << problems[i].trial << " | " << problems[i].slot
         << " | " << Fmt("%.6f", o.ratio) << " | " << (o.feasible ? "yes" : "no") << " | "
         << o.status << " |\n";
    }
  }
  if (!any) md << "None.\n";
  md << "\n";
}

// Problems where the reference found no feasible point: every solver's violation.
void WriteUnreachable(std::ostream& md, const std::vector<DrawnProblem>& problems,
                      const Outcomes& out, const Grouping& g) {
  if (g.unreachable <= 0) return;
  md << "## Problems without a feasible point (reference found none)\n\n"
        "| problem | scheme | gamma_c | slot |";
  for (int s = 0; s < kNumSolvers; ++s) md << ' ' << kSolverName[s] << " violation [m] |";
  md << "\n|---:|---|---|---:|";
  for (int s = 0; s < kNumSolvers; ++s) md << "---:|";
  md << "\n";
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (!out[i][kReference].reported_failure) continue;
    md << "| " << i << " | " << problems[i].scheme << " | " << problems[i].gamma << " | "
       << problems[i].slot << " |";
    for (int s = 0; s < kNumSolvers; ++s) md << ' ' << Fmt("%.3g", out[i][s].max_violation_m) << " |";
    md << "\n";
  }
  md << "\n";
}

// Each solver's label and settings, the Python peer's start-up checks.
void WriteSolverSettings(std::ostream& md, const Scenario& scenario, const Args& args,
                         const Solvers& solvers) {
  const SlsqpPeer& slsqp = solvers.slsqp;
  md << "## Solvers and settings\n\n";
  for (int s = 0; s < kNumSolvers; ++s) md << "- `" << kSolverName[s] << "`: " << kSolverLabel[s] << ".\n";
  md << "- `sca_proximal`, `sca_letter`: ScaOptions::FromScenario (k_max "
     << scenario.sca_max_iterations << ", eta " << scenario.sca_rel_tolerance
     << ", max_restarts " << solvers.prox_opt.max_restarts
     << " (restarts are used by the proximal surrogate only)); iterations = SCA "
        "iterations of the returned run.\n";
  md << "- `slsqp`: NLopt " << "LD_SLSQP, variables (q - p)/(Vmax dT), objective CRB/CRB(p), "
        "dimensionless constraints (mobility |x_m|^2 <= 1, separation 1 - |q1-q2|^2/d_min^2 <= 0, "
        "SNR disc |q1-u|^2/r_max^2 <= 1); xtol_rel " << Fmt("%g", slsqp.options().xtol_rel)
     << ", ftol_rel " << Fmt("%g", slsqp.options().ftol_rel) << ", constraint tolerance "
     << Fmt("%g", slsqp.options().constraint_tol) << ", maxeval " << slsqp.options().maxeval
     << "; start = previous positions; no repair, no restarts.\n";
  md << "- `cvxopt_sca`: see the header of `bench/cvxopt_sca_peer.py` (the letter's linear "
        "surrogate, mobility SOCs, eq. 35, the S-procedure LMI as a real symmetric "
     << 2 * (scenario.num_tx_antennas + 1) << "x" << 2 * (scenario.num_tx_antennas + 1)
     << " block in (amplitude, multiplier), the amplitude bounded below by its tangent in "
        "d1^2 (a second-order cone in q1), so every iterate meets the true robust constraint; "
        "cvxopt conelp, default tolerances, 1 BLAS thread); interpreter `" << args.python
     << "`; its start-up check: channel model vs the C++ disc "
     << Fmt("%.1e", solvers.python.ready().value("disc_check_rel", -1.0))
     << " relative, amplitude convex in d1^2: "
     << (solvers.python.ready().value("amplitude_convex_in_d2", false) ? "yes" : "NO") << ".\n";
  md << "- `reference`: ReferenceSolver with default ReferenceOptions.\n";
}

// Repeats that disagreed, the run's wall time, where the rows are.
void WriteRunFooter(std::ostream& md, const Outcomes& out, const RunFacts& run) {
  std::array<int, kNumSolvers> inconsistent{};
  std::array<double, kNumSolvers> repeat_dev{};
  for (const auto& row : out) {
    for (int s = 0; s < kNumSolvers; ++s) {
      inconsistent[s] += row[s].consistent ? 0 : 1;
      repeat_dev[s] = std::max(repeat_dev[s], row[s].repeat_dev_m);
    }
  }
  md << "- Problems where a repeat returned a different point than the first (largest "
        "difference; the first repeat's point is scored):";
  for (int s = 0; s < kNumSolvers; ++s) {
    md << (s ? "," : "") << " " << kSolverName[s] << " " << inconsistent[s];
    if (inconsistent[s] > 0) md << " (" << Fmt("%.1e", repeat_dev[s]) << " m)";
  }
  md << ".\n";
  md << "- Wall time of the whole run: "
     << Fmt("%.0f s", std::chrono::duration<double>(Clock::now() - run.wall0).count()) << ".\n";
  md << "- Per problem and solver: `" << run.args.csv << "`.\n";
}

// Step 9: --md, the tables in reading order; also printed on stdout.
bool WriteMarkdown(const Scenario& scenario, const std::vector<DrawnProblem>& problems,
                   const Outcomes& out, const Solvers& solvers, const RunFacts& run) {
  const Grouping g = GroupProblems(problems, out);
  std::ostringstream md;
  WriteHeader(md, run, g, problems.size());
  WriteGroupTables(md, out, g);
  WriteClassTimes(md, out, g);
  WriteSpeedRatios(md, out, g.groups[0]);
  WriteAimCheck(md, out, g.groups[0]);
  WriteSpeedAims(md, out, g);
  WriteAboveReference(md, problems, out);
  WriteUnreachable(md, problems, out, g);
  WriteSolverSettings(md, scenario, run.args, solvers);
  WriteRunFooter(md, out, run);
  std::ofstream f(run.args.md);
  f << md.str();
  std::cout << md.str();
  return static_cast<bool>(f);
}

int Main(int argc, char** argv) {
  Args args;
  if (!ParseArgs(argc, argv, &args)) return 2;
  if (args.commit.empty()) args.commit = Shell("git rev-parse --short HEAD 2>/dev/null");
  const std::string load_start = LoadAvg();
  const auto wall0 = Clock::now();

  const Scenario scenario;  // the default "paper" scenario
  const DrawSpec spec = DrawSpec::PeerDefault();
  const std::vector<DrawnProblem> problems = DrawProblems(scenario, spec, args.limit);
  if (!WriteProblems(args.problems, scenario, problems)) return 1;
  const RunFacts run{args, spec, load_start, ReconstructionError(scenario, problems), wall0};

  Solvers solvers(scenario, args);
  Outcomes out = SolveAll(problems, args, solvers);
  Score(scenario, problems, &out);
  WriteCsv(args.csv, problems, out);
  return WriteMarkdown(scenario, problems, out, solvers, run) ? 0 : 1;
}

}  // namespace
}  // namespace bisac::bench

int main(int argc, char** argv) {
  try {
    return bisac::bench::Main(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "peer_comparison: " << e.what() << "\n";
    return 1;
  }
}
