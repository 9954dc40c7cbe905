"""Shared helpers of the install tests: the version of drivecal::kVersion, the --help pages of an
executable and its subcommands (CLI11's layout), and the text of a troff man page."""

import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path


def read_version(version_header: str) -> str:
    """drivecal::kVersion as configured into the build tree's drivecal/core/version.hpp."""
    text = Path(version_header).read_text(encoding="utf-8")
    m = re.search(r'kVersion\s*=\s*"([^"]+)"', text)
    if not m:
        raise SystemExit(f"{version_header}: no kVersion = \"...\" found")
    return m.group(1)


@dataclass
class HelpPage:
    """One --help page: the option names (-o, --output), positional names, subcommand names."""
    path: tuple  # subcommand path, () for the executable itself
    text: str
    options: list = field(default_factory=list)
    positionals: list = field(default_factory=list)
    subcommands: list = field(default_factory=list)


def parse_help(text: str, path: tuple = ()) -> HelpPage:
    """Parses CLI11's help: "Options:" / "Positionals:" / "Subcommands:" sections whose entries
    start in column 2 (continuation lines are indented further)."""
    page = HelpPage(path=path, text=text)
    section = None
    for line in text.splitlines():
        if line and not line[0].isspace() and line.rstrip().endswith(":"):
            section = line.strip()[:-1].lower()
            continue
        if not line.startswith("  ") or line.startswith("   ") or not line.strip():
            continue
        first = line.split()[0]
        if first.startswith("-"):
            page.options.extend(n for n in first.split(",") if n)
        elif section == "positionals":
            page.positionals.append(first)
        elif section == "subcommands":
            page.subcommands.append(first)
    return page


def run(args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(args, capture_output=True, text=True, timeout=60, **kwargs)


def help_pages(executable: str) -> list:
    """The --help page of the executable and of every subcommand below it, depth first. Raises
    SystemExit when a --help does not exit 0."""
    pages = []

    def visit(path):
        r = run([executable, *path, "--help"])
        if r.returncode != 0:
            raise SystemExit(f"{executable} {' '.join(path)} --help: exit {r.returncode}\n"
                             f"{r.stdout}{r.stderr}")
        page = parse_help(r.stdout, path)
        if not page.options:
            raise SystemExit(f"{executable} {' '.join(path)} --help lists no options:\n{r.stdout}")
        pages.append(page)
        for sub in page.subcommands:
            visit(path + (sub,))

    visit(())
    return pages


def man_text(troff: str) -> str:
    """A man page's words without troff: comments dropped, escapes for '-', fonts and the
    zero-width space removed."""
    lines = [l for l in troff.splitlines() if not l.startswith('.\\"')]
    text = "\n".join(lines)
    text = text.replace("\\-", "-").replace("\\&", "").replace("\\e", "\\")
    text = re.sub(r"\\f[BIRP]", "", text)
    return text


OPTION_RE = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")


def options_in(text: str) -> set:
    return set(OPTION_RE.findall(text))
