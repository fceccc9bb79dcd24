#!/usr/bin/env python3
"""Every command shown in the docs runs (issue 14; the rule is in docs/README.md).

For one page (--page README.md) or every page not in a list (--unlisted PAGE...), of README.md
and docs/*.md:

- every ```sh block is cut into commands (a command ends where `bash -n` accepts the lines so
  far: continuation lines, here-documents and multi-line loops stay whole) and each command runs
  in its own `bash -e -o pipefail -c` from the root of a scratch copy of the source tree, with
  `bisac` (and build/montecarlo/bisac) standing for the build's binary and every path under /tmp/
  redirected into the scratch folder. A command that exits non-zero, or runs longer than
  --timeout seconds, fails the test with the file, the line and the command;
- every ```text block that says "(run by scripts/NAME)", inside the block or on the line just
  above it, must show only commands that scripts/NAME really runs (after writing `bisac` for
  build/montecarlo/bisac and "$BISAC");
- a fence must be tagged: ```sh (run) and ```text (not run) for commands and output, or a
  language (```toml, ```python, ...); untagged, ```bash, ```shell and ```console blocks fail,
  since they would hide a command from this test;
- ```python blocks run when the `bisac` Python module is in the build tree, else they are
  reported as skipped;
- on README.md, the test command shown is exactly the one .ci/run calls, and the main command
  `bash scripts/run.sh` is shown.
- no page points at ../shared or SPEC.md (users have neither; docs/model.md is the model);
- every relative link points at a file of the tree, and a link with a #fragment into a page at
  one of its headings (GitHub's anchors); a link to a page of --pending (a page another change
  adds) that does not exist yet is reported, not failed.

Exit status: 0 pass, 1 fail, 77 skipped (the page does not exist yet).
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77
FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([^\s`]*)")
UNTAGGED_OR_HIDDEN = {"", "bash", "shell", "console", "shell-session", "zsh"}
QUICK_S = 20.0


class Block:
    def __init__(self, lang, start_line, lines, before):
        self.lang = lang              # the fence's tag, lower case
        self.start_line = start_line  # 1-based line of the first content line
        self.lines = lines            # the content lines
        self.before = before          # the last non-blank line above the fence


def parse_blocks(text):
    """The fenced blocks of a Markdown text."""
    blocks, lines = [], text.split("\n")
    i, last_text = 0, ""
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            if lines[i].strip():
                last_text = lines[i].strip()
            i += 1
            continue
        fence, lang = m.group(2), m.group(3).lower()
        j, body = i + 1, []
        while j < len(lines) and not lines[j].strip().startswith(fence):
            body.append(lines[j])
            j += 1
        blocks.append(Block(lang, i + 2, body, last_text))
        last_text = ""
        i = j + 1
    return blocks


def is_complete(snippet):
    """True when bash parses the snippet as whole commands."""
    if snippet.rstrip().endswith("\\"):
        return False
    r = subprocess.run(["bash", "-n"], input=snippet, capture_output=True, text=True)
    return r.returncode == 0 and "here-document" not in r.stderr


def split_commands(block):
    """[(line, command text)]: the block cut into whole shell commands."""
    out, acc, first = [], [], None
    for k, line in enumerate(block.lines):
        if not acc and (not line.strip() or line.strip().startswith("#")):
            continue
        if not acc:
            first = block.start_line + k
        acc.append(line)
        snippet = "\n".join(acc) + "\n"
        if is_complete(snippet):
            out.append((first, snippet))
            acc = []
    if acc:
        out.append((first, "\n".join(acc) + "\n"))  # incomplete: bash reports the syntax error
    return out


def make_sandbox(source, bisac):
    """A scratch copy of the source tree with bisac on PATH and the build's build/montecarlo/bisac
    and build/python in it; returns (scratch, root, env, tmp)."""
    scratch = tempfile.mkdtemp(prefix="bisac_docs_")
    root = os.path.join(scratch, "src")
    ignore_top = lambda d, names: [n for n in names if os.path.samefile(d, source)
                                   and (n.startswith("build") or n == ".git")]
    shutil.copytree(source, root, ignore=ignore_top, symlinks=True)
    os.makedirs(os.path.join(root, "build", "montecarlo"))
    os.symlink(bisac, os.path.join(root, "build", "montecarlo", "bisac"))
    # The Python module of the same build (docs/python.md: PYTHONPATH=build/python).
    python_dir = os.path.join(os.path.dirname(os.path.dirname(bisac)), "python")
    if os.path.isdir(python_dir):
        os.symlink(python_dir, os.path.join(root, "build", "python"))
    bindir = os.path.join(scratch, "bin")
    os.makedirs(bindir)
    os.symlink(bisac, os.path.join(bindir, "bisac"))
    tmp = os.path.join(scratch, "tmp")
    os.makedirs(tmp)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""), TMPDIR=tmp)
    return scratch, root, env, tmp


def run_sh_block(page, block, root, env, tmp, timeout_s, failures):
    for line, cmd in split_commands(block):
        shown = cmd.strip()
        sandboxed = re.sub(r"(?<![\w.])/tmp/", tmp + "/", cmd)
        t0 = time.monotonic()
        try:
            r = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", sandboxed], cwd=root, env=env,
                               capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            failures.append(f"{page}:{line}: `{shown}` ran longer than {timeout_s:.0f} s")
            continue
        dt = time.monotonic() - t0
        status = "ok" if r.returncode == 0 else f"exit {r.returncode}"
        print(f"{page}:{line}: {status} in {dt:.1f} s: {shown}")
        if dt > QUICK_S:
            print(f"  note: longer than {QUICK_S:.0f} s; keep docs commands quick (small --trials)")
        if r.returncode != 0:
            tail = "\n".join((r.stdout + r.stderr).strip().split("\n")[-8:])
            failures.append(f"{page}:{line}: `{shown}` exited {r.returncode}\n{tail}")


def normalize(command):
    """A command line as compared with a script: `bisac` for the binary, no comment, one space."""
    c = re.sub(r"\s#.*$", "", command)
    c = re.sub(r'"?\$\{?BISAC\}?"?|(?<![\w/])build/montecarlo/bisac', "bisac", c)
    return " ".join(c.split())


def script_lines(path):
    """The normalized lines of a script, continuation lines joined."""
    with open(path, encoding="utf-8") as f:
        text = f.read().replace("\\\n", " ")
    return [normalize(l) for l in text.split("\n") if l.strip() and not l.strip().startswith("#")]


RUN_BY = re.compile(r"\(run by (scripts/[\w.-]+)\)")


def check_run_by(page, block, root, failures):
    here = [m.group(1) for l in block.lines for m in RUN_BY.finditer(l)]
    above = [m.group(1) for m in RUN_BY.finditer(block.before)]
    scripts = here or above
    if not scripts:
        return
    for script in scripts:
        path = os.path.join(root, script)
        if not os.path.isfile(path):
            failures.append(f"{page}:{block.start_line}: says (run by {script}), which does not exist")
            continue
        known = script_lines(path)
        for k, raw in enumerate(block.lines):
            cmd = normalize(raw)
            if not cmd or RUN_BY.search(raw) or raw.strip().startswith("#"):
                continue
            if not any(cmd in s for s in known):
                failures.append(f"{page}:{block.start_line + k}: `{raw.strip()}` is not in {script}")
            else:
                print(f"{page}:{block.start_line + k}: in {script}: {raw.strip()}")


def find_python_module(build_dir):
    hits = sorted(glob.glob(os.path.join(build_dir, "**", "*bisac*.cpython-*.so"), recursive=True))
    if not hits:
        return None
    d = os.path.dirname(hits[0])
    return os.path.dirname(d) if os.path.basename(d) == "bisac" else d  # a package or a module


def run_python_block(page, block, root, env, module_dir, failures):
    if module_dir is None:
        print(f"{page}:{block.start_line}: python block skipped (no bisac module in the build tree)")
        return
    penv = dict(env, PYTHONPATH=module_dir + os.pathsep + env.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", "\n".join(block.lines)], cwd=root, env=penv,
                       capture_output=True, text=True, timeout=300)
    print(f"{page}:{block.start_line}: python block: exit {r.returncode}")
    if r.returncode != 0:
        failures.append(f"{page}:{block.start_line}: python block exited {r.returncode}\n{r.stderr[-800:]}")


def check_readme_commands(text, root, failures):
    ci_path = os.path.join(root, ".ci", "run")
    if not os.path.isfile(ci_path):
        failures.append("README.md: .ci/run, which must call the README's test command, is missing")
        return
    with open(ci_path, encoding="utf-8") as f:
        ci = [l.strip() for l in f if l.strip() and not l.startswith("#") and not l.startswith("set ")]
    test_cmd = ci[-1] if ci else ""
    shown = [l.strip().split("#")[0].strip() for l in text.split("\n")]
    if test_cmd not in shown:
        failures.append(f"README.md: the test command .ci/run calls (`{test_cmd}`) is not shown as a line")
    if "bash scripts/run.sh" not in shown:
        failures.append("README.md: the main command `bash scripts/run.sh` is not shown as a line")


LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def github_anchor(heading):
    """The anchor GitHub gives a Markdown heading."""
    h = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return h.replace(" ", "-")


def anchors_of(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    in_fence, out = False, set()
    for line in text.split("\n"):
        if FENCE.match(line):
            in_fence = not in_fence
        elif not in_fence and line.startswith("#"):
            out.add(github_anchor(line.lstrip("#")))
    return out


def check_links(page, text, source, pending, failures):
    in_fence = False
    for n, line in enumerate(text.split("\n"), start=1):
        if FENCE.match(line):
            in_fence = not in_fence
        if in_fence:
            continue
        for target in LINK.findall(line):
            if re.match(r"^[a-z]+:", target):
                continue  # https:, mailto:
            file_part, _, fragment = target.partition("#")
            rel = os.path.normpath(os.path.join(os.path.dirname(page), file_part)) if file_part else page
            path = os.path.join(source, rel)
            if not os.path.exists(path):
                if rel in pending:
                    print(f"{page}:{n}: links {rel}, which another change adds (not here yet)")
                else:
                    failures.append(f"{page}:{n}: links {target}: {rel} does not exist")
            elif fragment and rel.endswith(".md") and fragment not in anchors_of(path):
                failures.append(f"{page}:{n}: links {target}: {rel} has no heading #{fragment}")


def check_page(page, source, bisac, build_dir, timeout_s, pending):
    path = os.path.join(source, page)
    if not os.path.isfile(path):
        print(f"{page}: does not exist yet; skipped")
        return None
    with open(path, encoding="utf-8") as f:
        text = f.read()
    failures = []
    scratch, root, env, tmp = make_sandbox(source, bisac)
    module_dir = find_python_module(build_dir)
    try:
        if page == "README.md":
            check_readme_commands(text, root, failures)
        check_links(page, text, source, pending, failures)
        for n, line in enumerate(text.split("\n"), start=1):
            if "../shared" in line or "SPEC.md" in line:  # users have no shared/ folder
                failures.append(f"{page}:{n}: points at the model contract's source; link docs/model.md")
        for block in parse_blocks(text):
            if block.lang in UNTAGGED_OR_HIDDEN:
                failures.append(f"{page}:{block.start_line - 1}: a ```{block.lang} fence: tag commands "
                                "```sh (run by the docs test) or ```text (not run)")
            elif block.lang == "sh":
                run_sh_block(page, block, root, env, tmp, timeout_s, failures)
            elif block.lang == "text":
                check_run_by(page, block, root, failures)
            elif block.lang == "python":
                run_python_block(page, block, root, env, module_dir, failures)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--source", required=True, help="the source tree (repository root)")
    ap.add_argument("--bisac", required=True, help="the build's bisac binary")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per command")
    ap.add_argument("--pending", nargs="*", default=[], help="pages other changes add: a link to one "
                    "that does not exist yet is reported, not failed")
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--page", help="one page, relative to the source tree")
    group.add_argument("--unlisted", nargs="*", help="every README.md / docs/*.md page not listed")
    a = ap.parse_args()
    source, bisac = os.path.abspath(a.source), os.path.abspath(a.bisac)
    build_dir = os.path.dirname(os.path.dirname(bisac))
    if a.page is not None:
        pages = [a.page]
    else:
        every = ["README.md"] + sorted(os.path.relpath(p, source)
                                       for p in glob.glob(os.path.join(source, "docs", "*.md")))
        pages = [p for p in every if p not in set(a.unlisted)]
    failures, checked = [], 0
    for page in pages:
        f = check_page(page, source, bisac, build_dir, a.timeout, set(a.pending))
        if f is not None:
            checked += 1
            failures += f
    if failures:
        print("\nFAILED:\n" + "\n\n".join(failures))
        return 1
    if checked == 0:
        print("no page to check; skipped")
        return SKIP
    print(f"{checked} page(s): every command ran")
    return 0


if __name__ == "__main__":
    sys.exit(main())
