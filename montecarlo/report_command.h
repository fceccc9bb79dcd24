// `bisac report DIR` (and `bisac run ... --report`): a campaign folder's figures and one
// self-contained HTML page, written into DIR/report/. The drawing is the Python package's
// (bisac.report, matplotlib); this runs it as `PYTHON -m bisac.report DIR` with
//
//   PYTHON   Debian's python3 with matplotlib, found as scripts/find_python.sh finds it:
//            /usr/bin/python3, then python3 on PATH, then /usr/local/bin/python3, the first
//            that imports matplotlib; $BISAC_PYTHON instead, when set;
//   the package  beside this binary: BIN/../python (the build tree: build/montecarlo/bisac,
//            build/python/bisac) or BIN/../lib/python3.*/site-packages (an installed prefix,
//            P/bin/bisac), prepended to PYTHONPATH.
//
// Exit status: the report's (0; 2 for a bad folder, which it names); 2 when DIR does not
// exist, no python3 imports matplotlib or the package is not found (saying which).
#ifndef BISAC_MONTECARLO_REPORT_COMMAND_H_
#define BISAC_MONTECARLO_REPORT_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

namespace bisac {

struct ReportOptions {
  std::string dir;     // the campaign folder: summary.csv, meta.json (`bisac run`'s output)
  bool quiet = false;  // no summary line on stderr
};

// The interpreters tried, in order: {$BISAC_PYTHON} when set, else /usr/bin/python3, the
// python3 on PATH, /usr/local/bin/python3 (existing files only, no duplicates).
std::vector<std::string> ReportPythonCandidates();

// The folders that may hold the package bisac/report/, for the binary at `exe`.
std::vector<std::string> ReportPackageDirs(const std::string& exe);

// Runs the report; messages go to `err` prefixed "bisac report: ".
int ReportCommand(const ReportOptions& options, std::ostream& err);

}  // namespace bisac

#endif  // BISAC_MONTECARLO_REPORT_COMMAND_H_
