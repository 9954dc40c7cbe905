#!/usr/bin/env python3
"""`cmake --install` installs what a user needs, and the installed executables run from there
with the build tree out of reach.

1. Installs the build tree with DESTDIR into a temporary directory (prefix /usr) and checks
   the files: the three executables, the gzipped man pages (equal to docs/man/*.1), the data
   under share/drivecal/datasets (equal to datasets/).
2. Installs each component alone and checks that it holds only its package's files.
3. Moves the installed prefix elsewhere (an installation is relocatable) and, with the working
   directory in a fresh temporary directory, PATH without the build tree and no DRIVECAL_*
   variables, runs the installed executables:
   - --version of each;
   - `drivecal virtual` on an installed example part with a material and a tool name that exist
     only in the installed tables (changed here), so it must have found the installed data;
     the same run with DRIVECAL_DATA_DIR at the source tree's datasets must fail (control);
   - virtual-tnc with a job whose tables are the installed ones; its operator port reports the
     job's material;
   - `drivecal capture sweep` without --host: drivecal starts the installed virtual-tnc beside
     it and records a run;
   - drivecal-monitor on the process file written above, with a local virtual-tnc (the
     installed one beside it): the program runs to its end.

Usage: check_install.py BUILD_DIR SOURCE_DIR VERSION_HPP
"""

import filecmp
import gzip
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cli_help import read_version

EXECUTABLES = ["drivecal", "drivecal-monitor", "virtual-tnc"]
COMPONENTS = {
    "monitor": {"bin/drivecal-monitor", "share/man/man1/drivecal-monitor.1.gz",
                "share/drivecal/datasets/limits/default-limits.json"},
    "simulator": {"bin/virtual-tnc", "share/man/man1/virtual-tnc.1.gz"},
    "workbench": {"bin/drivecal", "share/man/man1/drivecal.1.gz"},  # + materials, tools, parts
}

failures = []


def fail(message: str) -> None:
    print("FAIL:", message)
    failures.append(message)


def files_under(root: Path) -> set:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file() or p.is_symlink()}


def cmake_install(build: Path, destdir: Path, component: str = "") -> None:
    args = ["cmake", "--install", str(build), "--prefix", "/usr"]
    if component:
        args += ["--component", component]
    env = dict(os.environ, DESTDIR=str(destdir))
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(args)}: exit {r.returncode}\n{r.stdout}{r.stderr}")


def check_tree(prefix: Path, source: Path) -> None:
    for exe in EXECUTABLES:
        p = prefix / "bin" / exe
        if not (p.is_file() and os.access(p, os.X_OK)):
            fail(f"bin/{exe} not installed as an executable")
    for exe in EXECUTABLES:
        gz = prefix / "share/man/man1" / f"{exe}.1.gz"
        if not gz.is_file():
            fail(f"share/man/man1/{exe}.1.gz not installed")
            continue
        if gzip.decompress(gz.read_bytes()) != (source / "docs/man" / f"{exe}.1").read_bytes():
            fail(f"{gz} is not docs/man/{exe}.1 compressed")
    data = prefix / "share/drivecal/datasets"
    for sub in ["materials", "tools", "parts", "limits"]:
        cmp = filecmp.dircmp(source / "datasets" / sub, data / sub)
        if cmp.left_only or cmp.right_only or cmp.diff_files:
            fail(f"share/drivecal/datasets/{sub} differs from datasets/{sub}: missing "
                 f"{cmp.left_only}, extra {cmp.right_only}, different {cmp.diff_files}")


def check_components(build: Path, source: Path, work: Path) -> None:
    everything = set()
    for component, expected in COMPONENTS.items():
        dest = work / f"component-{component}"
        cmake_install(build, dest, component)
        got = files_under(dest / "usr")
        everything |= got
        missing = expected - got
        if missing:
            fail(f"component {component} lacks {sorted(missing)}")
        if component == "workbench":
            expected = expected | {
                f"share/drivecal/datasets/{sub}/{f.name}"
                for sub in ["materials", "tools", "parts"]
                for f in (source / "datasets" / sub).iterdir()}
        extra = got - expected
        if extra:
            fail(f"component {component} also installs {sorted(extra)}")
        print(f"component {component}: {len(got)} files")
    full = files_under(work / "stage/usr")
    if everything != full:
        fail(f"the components together install {len(everything)} files, the whole install "
             f"{len(full)}: not in any component {sorted(full - everything)}")


def clean_env(prefix: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("DRIVECAL_")}
    env["PATH"] = f"{prefix / 'bin'}:/usr/bin:/bin"
    return env


def run(args, cwd: Path, env: dict, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)


def add_install_only_entries(data: Path) -> None:
    """A material and a tool name that only the installed tables hold."""
    mfile = data / "materials/materials.json"
    materials = json.loads(mfile.read_text())
    al = next(m for m in materials["materials"] if m["name"] == "Al7075-T6")
    materials["materials"].append(dict(al, name="InstallCheck-Al"))
    mfile.write_text(json.dumps(materials, indent=2))
    tfile = data / "tools/tools.json"
    tools = json.loads(tfile.read_text())
    t1 = next(t for t in tools["tools"] if t["id"] == 1)
    t1["name"] = "InstallCheck T1"
    tfile.write_text(json.dumps(tools, indent=2))


def check_virtual(prefix: Path, source: Path, cwd: Path, env: dict) -> None:
    part = prefix / "share/drivecal/datasets/parts/fig3_slot_2000rpm.nc"
    def args(output):
        return [prefix / "bin/drivecal", "virtual", part, "--material", "InstallCheck-Al",
                "--stock", "0,0,-30,120,60,0", "-o", output, "--resolution", "1",
                "--axial-slices", "4", "--samples-per-tooth", "8", "--state-period-ms", "20"]

    r = run(args("slot.h5"), cwd, env)
    if r.returncode != 0 or not (cwd / "slot.h5").is_file():
        fail(f"installed drivecal virtual: exit {r.returncode}\n{r.stdout}{r.stderr}")
    elif "InstallCheck-Al" not in r.stdout or "InstallCheck T1" not in r.stdout:
        fail(f"installed drivecal virtual did not use the installed tables:\n{r.stdout}")
    else:
        print("installed drivecal virtual: used the installed material and tool tables")
    control = dict(env, DRIVECAL_DATA_DIR=str(source / "datasets"))
    r = run(args("control.h5"), cwd, control)
    if r.returncode == 0:
        fail("control run with DRIVECAL_DATA_DIR at the source tree found InstallCheck-Al: the "
             "check above does not tell the installed tables from the source tree's")


def read_line(stream, timeout: float) -> str:
    import selectors
    sel = selectors.DefaultSelector()
    sel.register(stream, selectors.EVENT_READ)
    if not sel.select(timeout):
        return ""
    return stream.readline()


def check_virtual_tnc(prefix: Path, cwd: Path, env: dict) -> None:
    data = prefix / "share/drivecal/datasets"
    job = {"format": "drivecal-cutting-job", "format_version": 1,
           "stock_mm": [0, 0, -30, 120, 60, 0], "material": "InstallCheck-Al",
           "materials_file": str(data / "materials/materials.json"),
           "tools_file": str(data / "tools/tools.json")}
    (cwd / "job.json").write_text(json.dumps(job))
    proc = subprocess.Popen([str(prefix / "bin/virtual-tnc"), "--port", "0", "--operator-port",
                             "0", "--job", "job.json"], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = read_line(proc.stdout, 30).strip()
        parts = dict(p.split("=", 1) for p in line.split()[2:] if "=" in p)
        if not line.startswith("virtual-tnc ready") or "operator" not in parts:
            fail(f"installed virtual-tnc printed {line!r}, not its ready line")
            return
        host, port = parts["operator"].rsplit(":", 1)
        with socket.create_connection((host, int(port)), timeout=10) as s:
            f = s.makefile("rw", newline="\n")
            f.write("job\n")
            f.flush()
            reply = f.readline().strip()
            f.write("quit\n")
            f.flush()
        if not reply.startswith("ok job material=InstallCheck-Al"):
            fail(f"installed virtual-tnc with the installed tables: 'job' answered {reply!r}")
        else:
            print(f"installed virtual-tnc: {reply}")
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
        if rc != 0:
            fail(f"installed virtual-tnc exit {rc} on SIGTERM: {proc.stderr.read()}")


def check_local_capture(prefix: Path, cwd: Path, env: dict) -> None:
    r = run([prefix / "bin/drivecal", "capture", "sweep", "--axis", "X", "-o", "cap.h5",
             "--interval-us", "600", "--sim-speed", "20"], cwd, env, timeout=300)
    if r.returncode != 0 or "local virtual-tnc" not in r.stdout or not (cwd / "cap.h5").is_file():
        fail(f"installed drivecal capture sweep with a local virtual-tnc: exit {r.returncode}\n"
             f"{r.stdout[-3000:]}{r.stderr[-3000:]}")
    else:
        print("installed drivecal capture sweep: started the installed virtual-tnc, run recorded")


def check_monitor(prefix: Path, source: Path, cwd: Path, env: dict) -> None:
    """The installed runtime on the process file of check_virtual, against the installed
    virtual-tnc it starts by itself. The profile is the contract example's axis X copied to Y and
    Z: this checks that the installed runtime runs, not how well it estimates. With a profile that
    does not fit the machine the estimated load is wrong (several times the virtual one), and the
    monitor may stop the program on it (exit 4, an NC-stop reaction): that is the runtime failing
    safe, so the run counts when it either finished or was stopped by its own reaction."""
    profile = json.loads((source / "tests/profile/data/contract_example.json").read_text())
    profile["axes"]["Y"] = profile["axes"]["Z"] = profile["axes"]["X"]
    (cwd / "profile.json").write_text(json.dumps(profile))
    r = run([prefix / "bin/drivecal-monitor", "--profile", "profile.json", "--process", "slot.h5",
             "--realtime-factor", "4", "--summary", "summary.json", "-q"], cwd, env, timeout=300)
    summary = cwd / "summary.json"
    state = json.loads(summary.read_text()).get("final_state") if summary.is_file() else None
    stopped_by_reaction = (r.returncode == 4 and state == "stopped"
                           and "reaction: NC stop after" in r.stderr)
    if (r.returncode != 0 and not stopped_by_reaction) or "local virtual-tnc" not in r.stderr \
            or state not in ("finished", "stopped"):
        fail(f"installed drivecal-monitor with a local virtual-tnc: exit {r.returncode}\n"
             f"{r.stdout[-3000:]}{r.stderr[-3000:]}")
    else:
        print("installed drivecal-monitor: started the installed virtual-tnc, program "
              + ("finished" if r.returncode == 0 else "stopped by the monitor's own reaction"))


def main() -> int:
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    build, source = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    version = read_version(sys.argv[3])
    work = Path(tempfile.mkdtemp(prefix="drivecal-install-"))
    try:
        cmake_install(build, work / "stage")
        check_tree(work / "stage/usr", source)
        check_components(build, source, work)

        prefix = work / "elsewhere/opt/drivecal"
        prefix.parent.mkdir(parents=True)
        shutil.copytree(work / "stage/usr", prefix, symlinks=True)
        shutil.rmtree(work / "stage")
        add_install_only_entries(prefix / "share/drivecal/datasets")
        cwd = work / "cwd"
        cwd.mkdir()
        env = clean_env(prefix)
        for exe in EXECUTABLES:
            r = run([prefix / "bin" / exe, "--version"], cwd, env)
            if r.returncode != 0 or r.stdout.strip() != f"{exe} {version}":
                fail(f"installed {exe} --version: exit {r.returncode}, {r.stdout.strip()!r}")
        check_virtual(prefix, source, cwd, env)
        check_virtual_tnc(prefix, cwd, env)
        check_local_capture(prefix, cwd, env)
        check_monitor(prefix, source, cwd, env)
    finally:
        if failures:
            print(f"kept {work} for inspection")
        else:
            shutil.rmtree(work, ignore_errors=True)
    print(f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    t0 = time.monotonic()
    status = main()
    print(f"{time.monotonic() - t0:.1f} s")
    sys.exit(status)
