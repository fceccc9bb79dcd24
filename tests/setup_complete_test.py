#!/usr/bin/env python3
"""Nothing the set-up installed may vanish from the test command silently.

python/CMakeLists.txt leaves the Python module out, and with it every
python_* test, when it finds no pybind11; a notebook test without Jupyter
would skip. Both are right on a machine without those packages and wrong on
one where scripts/setup.sh (--tests) installed them. So: where dpkg says
pybind11-dev and python3-dev are installed, the module must have been built
(--python-module ON; LEFT_OUT: the build left it out on purpose, with
-DBISAC_BUILD_PYTHON=OFF or in a sanitizer or fuzzer build); where python3-nbclient and python3-ipykernel are, the
module's interpreter must import nbclient and nbformat and find the
`python3` kernel. Exit 0 pass, 1 fail (never a skip).

    setup_complete_test.py --python-module ON|OFF|LEFT_OUT --python /usr/bin/python3
"""
import argparse
import shutil
import subprocess
import sys


def installed(package):
    done = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package], capture_output=True, text=True)
    return done.returncode == 0 and "install ok installed" in done.stdout


KERNEL_CHECK = ("import nbclient, nbformat, ipykernel\n"
                "from jupyter_client.kernelspec import KernelSpecManager\n"
                "print(KernelSpecManager().get_kernel_spec('python3').argv[0])\n")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--python-module", choices=["ON", "OFF", "LEFT_OUT"], required=True)
    parser.add_argument("--python", default="")
    a = parser.parse_args()
    if shutil.which("dpkg-query") is None:
        print("no dpkg-query: not a Debian set-up, nothing to check")
        return 0
    failures = []
    if installed("pybind11-dev") and installed("python3-dev"):
        if a.python_module == "LEFT_OUT":
            print("pybind11 installed; the Python module is left out of this build on purpose")
        elif a.python_module != "ON":
            failures.append("pybind11-dev and python3-dev are installed, but the Python module was "
                            "not built (see the configure log: 'bisac: the Python module is not "
                            "built'), so every python_* test is missing")
        else:
            print("pybind11 installed: the Python module is built")
    if installed("python3-nbclient") and installed("python3-ipykernel") and a.python_module != "LEFT_OUT":
        if not a.python:
            failures.append("Jupyter is installed but there is no Python module interpreter to run "
                            "the notebook test with")
        else:
            done = subprocess.run([a.python, "-c", KERNEL_CHECK], capture_output=True, text=True)
            if done.returncode != 0:
                failures.append(f"Jupyter is installed but {a.python} cannot run the notebook "
                                f"test: {done.stderr.strip().splitlines()[-1:]}")
            else:
                print(f"Jupyter installed: nbclient imports, kernel python3 runs {done.stdout.strip()}")
    for f in failures:
        print("FAILED: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
