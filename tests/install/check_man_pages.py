#!/usr/bin/env python3
"""The man pages (docs/man/NAME.1) cannot drift from the executables' --help:

- every option, positional and subcommand that `NAME [SUB...] --help` lists is documented, a
  subcommand's options in a section whose title names the subcommand (".SS \"drivecal refit\"",
  ".SS \"Control options (capture sweep, capture impulse)\""), the executable's own options in
  an OPTIONS section;
- every option a .TP entry documents exists in the --help of the subcommands its section names
  (or of the executable), so options removed from the code do not linger in the page;
- .TH names "drivecal <drivecal::kVersion>", NAME starts with "NAME -";
- groff -man -ww finds nothing to warn about.

Usage: check_man_pages.py VERSION_HPP MAN_DIR NAME=EXECUTABLE...
"""

import re
import shutil
import subprocess
import sys
from pathlib import Path

from cli_help import help_pages, man_text, options_in, read_version

ALWAYS = {"-h", "--help"}


def sections(text: str) -> list:
    """(title, body) per .SH / .SS heading, in order."""
    result = [("", [])]
    for line in text.splitlines():
        m = re.match(r'^\.(SH|SS)\s+"?(.*?)"?\s*$', line)
        if m:
            result.append((m.group(2), []))
        else:
            result[-1][1].append(line)
    return [(title, "\n".join(body)) for title, body in result]


def names(title: str, sub: str) -> bool:
    return re.search(r"(?<![\w-])" + re.escape(sub) + r"(?![\w-])", title) is not None


def tp_heads(body: str) -> list:
    lines = body.splitlines()
    return [lines[i + 1] for i, l in enumerate(lines[:-1]) if l.strip() == ".TP"]


def check(name: str, executable: str, man_dir: Path, version: str) -> list:
    failures = []
    page_file = man_dir / f"{name}.1"
    if not page_file.is_file():
        return [f"{page_file}: missing"]
    raw = page_file.read_text(encoding="utf-8")
    text = man_text(raw)
    th = next((l for l in raw.splitlines() if l.startswith(".TH ")), "")
    if f'"drivecal {version}"' not in th:
        failures.append(f"{page_file}: .TH line {th!r} does not name \"drivecal {version}\"")
    if not re.search(r"^\.SH NAME\n" + re.escape(name) + r" - ", text, re.M):
        failures.append(f"{page_file}: the NAME section does not start with '{name} - '")

    secs = sections(text)
    pages = help_pages(executable)
    all_options = set().union(*(set(p.options) for p in pages))
    checked = 0
    for page in pages:
        if page.path:
            sub = " ".join(page.path)
            where = [body for title, body in secs if names(title, sub)]
            if not page.subcommands and not any(
                    title == f"{name} {sub}" for title, _ in secs):
                failures.append(f"{page_file}: no section .SS \"{name} {sub}\"")
            label = f"{name} {sub}"
        else:
            where = [body for title, body in secs if title.endswith("OPTIONS")]
            label = name
            if not where:
                failures.append(f"{page_file}: no OPTIONS section")
        documented = set().union(*(options_in(b) for b in where)) if where else set()
        words = "\n".join(where)
        for option in page.options:
            checked += 1
            if option in ALWAYS and option in options_in(text):
                continue
            if option not in documented:
                failures.append(f"{page_file}: '{label} --help' lists {option}, the page does "
                                f"not document it there")
        for positional in page.positionals:
            checked += 1
            if not re.search(r"(?<!\w)" + re.escape(positional) + r"(?!\w)", words):
                failures.append(f"{page_file}: '{label}' positional {positional} undocumented")
        for sub in page.subcommands:
            checked += 1
            if not re.search(r"(?<![\w-])" + re.escape(sub) + r"(?![\w-])", text):
                failures.append(f"{page_file}: subcommand '{label} {sub}' never mentioned")

    # The other way round: what the page documents exists.
    for title, body in secs:
        subs = [p for p in pages if p.path and names(title, " ".join(p.path))]
        allowed = (set().union(*(set(p.options) for p in subs)) | ALWAYS) if subs else all_options
        for head in tp_heads(body):
            for option in options_in(head):
                if option not in allowed:
                    failures.append(f"{page_file}: section '{title}' documents {option}, which "
                                    f"no matching --help lists")

    if shutil.which("groff"):
        r = subprocess.run(["groff", "-man", "-ww", "-z", str(page_file)], capture_output=True,
                           text=True)
        if r.returncode != 0 or r.stderr.strip():
            failures.append(f"{page_file}: groff warnings:\n{r.stderr}")
    print(f"{page_file.name}: {len(pages)} help pages, {checked} options/positionals/"
          f"subcommands checked")
    return failures


def main() -> int:
    if len(sys.argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    version = read_version(sys.argv[1])
    man_dir = Path(sys.argv[2])
    failures = []
    for arg in sys.argv[3:]:
        name, _, executable = arg.partition("=")
        failures += check(name, executable, man_dir, version)
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
