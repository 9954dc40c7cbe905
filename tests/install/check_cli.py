#!/usr/bin/env python3
"""Every executable answers --help and --version: exit 0, a usage text with options, and
"<name> <drivecal::kVersion>" as the whole version output; every subcommand's --help exits 0.

Usage: check_cli.py VERSION_HPP NAME=EXECUTABLE...
"""

import sys

from cli_help import help_pages, read_version, run


def check(name: str, executable: str, version: str) -> list:
    failures = []
    r = run([executable, "--version"])
    if r.returncode != 0:
        failures.append(f"{name} --version: exit {r.returncode}: {r.stderr.strip()}")
    expected = f"{name} {version}"
    if r.stdout.strip() != expected:
        failures.append(f"{name} --version printed {r.stdout.strip()!r}, expected {expected!r}")
    try:
        pages = help_pages(executable)
    except SystemExit as e:
        return failures + [str(e)]
    top = pages[0]
    for wanted in ("-h", "--help", "--version"):
        if wanted not in top.options:
            failures.append(f"{name} --help does not list {wanted}")
    if "Usage:" not in top.text:
        failures.append(f"{name} --help has no usage line")
    for page in pages:
        label = " ".join((name, *page.path))
        print(f"{label}: --help exit 0, {len(page.options)} options, "
              f"{len(page.positionals)} positionals, {len(page.subcommands)} subcommands")
    print(f"{name} --version: {r.stdout.strip()}")
    return failures


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    version = read_version(sys.argv[1])
    failures = []
    for arg in sys.argv[2:]:
        name, _, executable = arg.partition("=")
        failures += check(name, executable, version)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
