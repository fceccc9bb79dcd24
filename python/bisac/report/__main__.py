"""python3 -m bisac.report DIR [--out OUT] [--quiet]: the report of a campaign
folder (bisac.report). Exit status 0; 2 for a bad folder or when matplotlib is
missing, with one line saying which; 1 if drawing fails."""

import argparse
import os
import sys


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m bisac.report",
                                 description="Figures and one HTML page of a campaign folder "
                                             "(summary.csv, meta.json): DIR/report/")
    ap.add_argument("dir", help="campaign folder, as `bisac run` writes it")
    ap.add_argument("--out", help="output folder (default: DIR/report)")
    ap.add_argument("--quiet", action="store_true", help="no summary line on stderr")
    ap.add_argument("--prog", default=ap.prog, help=argparse.SUPPRESS)  # `bisac report` names itself
    args = ap.parse_args(argv)
    try:
        import matplotlib  # noqa: F401
    except ImportError as e:
        print(f"{args.prog}: error: matplotlib is missing: {sys.executable} cannot import it ({e}); "
              "Debian: apt-get install python3-matplotlib (scripts/setup.sh installs it)",
              file=sys.stderr)
        return 2
    from . import ReportError, report
    try:
        index = report(args.dir, args.out)
    except ReportError as e:
        print(f"{args.prog}: error: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        out = os.path.dirname(index)
        n = sum(1 for name in os.listdir(out) if name.endswith(".png"))
        print(f"{args.prog}: wrote {index} and {n} figures (PNG + PDF) in {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
