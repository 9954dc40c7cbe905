#!/usr/bin/env python3
"""The Debian packages of cmake/Packaging.cmake.

build BUILD_DIR OUT_DIR
    Builds what the packages hold (the three executables and the man pages; nothing to do after
    a full build) and runs CPack's DEB generator into OUT_DIR.

check OUT_DIR SOURCE_DIR VERSION_HPP
    Reads the .deb files with dpkg-deb:
    - exactly the packages drivecal-monitor, drivecal-virtual-tnc and drivecal, version
      drivecal::kVersion, this machine's architecture;
    - each holds its executables, their man pages gzipped in usr/share/man/man1 and its data
      under usr/share/drivecal/datasets, and nothing of the other packages;
    - Depends: every package named is a Debian package with a candidate in this machine's apt
      indices (Debian 12) and installed here at a version that satisfies the relation (the build
      used these libraries), except our own; drivecal depends on drivecal-virtual-tnc of the
      same version; drivecal-monitor names no Ceres, NLopt, OpenCV, PLplot, glog or gflags;
    - unpacked (dpkg-deb -x) into a temporary root, the stripped executables print their
      version and `drivecal virtual` runs on a packaged example part with the packaged tables;
    - installs on a clean Debian 12: `apt-get install --simulate` of each .deb against an empty
      dpkg status (nothing installed) resolves every dependency from the Debian 12 indices; for
      drivecal-monitor the whole set of packages it would install holds no Ceres, NLopt,
      OpenCV or PLplot.
"""

import re
import subprocess
import sys
import tempfile
from pathlib import Path

from cli_help import read_version

PACKAGES = {
    "drivecal-monitor": {"executables": ["drivecal-monitor"], "data": ["limits"]},
    "drivecal-virtual-tnc": {"executables": ["virtual-tnc"], "data": []},
    "drivecal": {"executables": ["drivecal"], "data": ["materials", "tools", "parts"]},
}
RUNTIME = "drivecal-monitor"
FORBIDDEN_IN_RUNTIME = re.compile(r"^lib(ceres|nlopt|opencv|plplot|glog|gflags)")

failures = []


def fail(message: str) -> None:
    print("FAIL:", message)
    failures.append(message)


def sh(args, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, **kwargs)


def build(build_dir: Path, out_dir: Path) -> int:
    r = sh(["cmake", "--build", build_dir, "--target", "drivecal", "drivecal-monitor",
            "virtual-tnc", "drivecal_man_pages"], timeout=1700)
    if r.returncode != 0:
        print(r.stdout[-5000:], r.stderr[-5000:])
        return 1
    out_dir.mkdir(parents=True, exist_ok=True)
    for old in out_dir.glob("*.deb"):
        old.unlink()
    r = sh(["cpack", "-G", "DEB", "-B", out_dir, "--config", build_dir / "CPackConfig.cmake"],
           cwd=build_dir, timeout=600)
    print(r.stdout, r.stderr)
    return r.returncode


def parse_depends(field: str) -> list:
    """'a (>= 1), b | c' -> [[('a', '>=', '1')], [('b', '', ''), ('c', '', '')]]"""
    result = []
    for group in filter(None, (g.strip() for g in field.split(","))):
        alternatives = []
        for alt in group.split("|"):
            m = re.match(r"^\s*([a-z0-9][a-z0-9+.-]*)(?::\w+)?\s*(?:\(\s*([<>=]+)\s*([^)]+?)\s*\))?"
                         r"\s*$", alt)
            if not m:
                fail(f"cannot read the relation {alt!r}")
                continue
            alternatives.append((m.group(1), m.group(2) or "", m.group(3) or ""))
        result.append(alternatives)
    return result


def installed_version(name: str) -> str:
    r = sh(["dpkg-query", "-W", "-f", "${Status}\t${Version}", name])
    if r.returncode != 0:
        return ""
    status, _, version = r.stdout.partition("\t")
    return version if status.endswith(" installed") else ""


def has_archive_candidate(name: str) -> bool:
    """The apt indices (not only /var/lib/dpkg/status) hold the package."""
    r = sh(["apt-cache", "policy", name])
    return bool(re.search(r"^\s+\d+\s+(https?|file|cdrom)\S*\s", r.stdout, re.M))


def is_provided(name: str) -> bool:
    """A virtual package (e.g. liblapack.so.3) that some package of the indices provides."""
    r = sh(["apt-cache", "showpkg", name])
    provides = r.stdout.partition("Reverse Provides:")[2]
    return any(line.strip() for line in provides.splitlines())


def check_depends(package: str, depends: str, version: str) -> None:
    groups = parse_depends(depends)
    if not groups:
        fail(f"{package}: no Depends")
    for group in groups:
        ours = [a for a in group if a[0] in PACKAGES]
        if ours:
            for name, op, ver in ours:
                if (op, ver) != ("=", version):
                    fail(f"{package}: Depends on {name} {op} {ver}, expected (= {version})")
            continue
        satisfied = False
        real = [a for a in group if has_archive_candidate(a[0])]
        if not real:
            fail(f"{package}: Depends group {group} names no package that an apt index of this "
                 f"machine (Debian 12) holds")
        for name, op, ver in group:
            if package == RUNTIME and FORBIDDEN_IN_RUNTIME.match(name):
                fail(f"{package} depends on {name}: the runtime must not pull it in")
            if (name, op, ver) not in real and not is_provided(name):
                fail(f"{package}: Depends names {name}, neither a package nor provided by one")
            have = installed_version(name)
            if have and (not op or sh(["dpkg", "--compare-versions", have, op.replace(
                    ">=", "ge").replace("<=", "le").replace(">>", "gt").replace(
                    "<<", "lt").replace("=", "eq"), ver]).returncode == 0):
                satisfied = True
        if not satisfied:
            fail(f"{package}: Depends group {group} is not satisfied by the installed packages "
                 f"the build used")
    if package == "drivecal":
        for needed in ["drivecal-virtual-tnc", "plplot-driver-cairo"]:
            if not any(a[0] == needed for g in groups for a in g):
                fail(f"drivecal does not depend on {needed}")


def check_contents(package: str, deb: Path, source: Path) -> None:
    r = sh(["dpkg-deb", "-c", deb])
    files = {line.split()[-1].lstrip(".") for line in r.stdout.splitlines()
             if not line.startswith("d")}
    spec = PACKAGES[package]
    expected = set()
    for exe in spec["executables"]:
        expected |= {f"/usr/bin/{exe}", f"/usr/share/man/man1/{exe}.1.gz"}
    for sub in spec["data"]:
        expected |= {f"/usr/share/drivecal/datasets/{sub}/{f.name}"
                     for f in (source / "datasets" / sub).iterdir()}
    missing = expected - files
    extra = files - expected
    if missing:
        fail(f"{deb.name} lacks {sorted(missing)}")
    if extra:
        fail(f"{deb.name} also holds {sorted(extra)}")
    modes = {line.split()[-1].lstrip("."): line.split()[0] for line in r.stdout.splitlines()}
    for exe in spec["executables"]:
        if not modes.get(f"/usr/bin/{exe}", "").startswith("-rwxr-xr-x"):
            fail(f"{deb.name}: /usr/bin/{exe} is not -rwxr-xr-x: {modes.get(f'/usr/bin/{exe}')}")
    print(f"{deb.name}: {len(files)} files")


def simulate_clean_install(debs: dict) -> None:
    """apt-get --simulate against an empty dpkg status: what a clean Debian 12 would install."""
    with tempfile.TemporaryDirectory() as tmp:
        status = Path(tmp) / "status"
        status.write_text("")
        for package, deb in debs.items():
            # drivecal needs drivecal-virtual-tnc: offer it as a local .deb too.
            targets = [deb] + ([debs["drivecal-virtual-tnc"]] if package == "drivecal" else [])
            r = sh(["apt-get", "install", "--simulate", "--no-install-recommends", "-q",
                    "-o", f"Dir::State::status={status}", "-o", "Debug::NoLocking=1",
                    *[str(t.resolve()) for t in targets]], timeout=300)
            installs = re.findall(r"^Inst (\S+)", r.stdout, re.M)
            if r.returncode != 0 or package not in installs:
                fail(f"apt-get --simulate install {deb.name} on an empty system: exit "
                     f"{r.returncode}\n{r.stdout[-3000:]}{r.stderr[-3000:]}")
                continue
            print(f"{deb.name}: a clean Debian 12 installs it with {len(installs) - 1} "
                  f"packages from the archive")
            if package == RUNTIME:
                bad = [p for p in installs if FORBIDDEN_IN_RUNTIME.match(p)]
                if bad:
                    fail(f"installing {deb.name} on a clean system pulls in {bad}")


def run_extracted(debs: dict, version: str) -> None:
    """The packaged (stripped) executables run and find the packaged data: every .deb unpacked
    into one directory, as dpkg would lay it out below /."""
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "root"
        for deb in debs.values():
            r = sh(["dpkg-deb", "-x", deb, root])
            if r.returncode != 0:
                fail(f"dpkg-deb -x {deb.name}: {r.stderr}")
                return
        env = {"PATH": f"{root / 'usr/bin'}:/usr/bin:/bin", "HOME": tmp}
        for package, spec in PACKAGES.items():
            for exe in spec["executables"]:
                r = sh([root / "usr/bin" / exe, "--version"], cwd=tmp, env=env, timeout=60)
                if r.returncode != 0 or r.stdout.strip() != f"{exe} {version}":
                    fail(f"{package}: usr/bin/{exe} --version: exit {r.returncode}, "
                         f"{r.stdout.strip()!r} {r.stderr.strip()}")
        part = root / "usr/share/drivecal/datasets/parts/fig3_slot_1000rpm.nc"
        r = sh([root / "usr/bin/drivecal", "virtual", part, "--material", "AISI1045", "--stock",
                "0,0,-30,120,60,0", "-o", "slot.h5", "--resolution", "1", "--axial-slices", "4",
                "--samples-per-tooth", "8", "--state-period-ms", "20"], cwd=tmp, env=env,
               timeout=120)
        if r.returncode != 0 or not (Path(tmp) / "slot.h5").is_file():
            fail(f"packaged drivecal virtual with the packaged tables: exit {r.returncode}\n"
                 f"{r.stdout}{r.stderr}")
        else:
            print("unpacked packages: --version of each, drivecal virtual on the packaged data")


def check(out_dir: Path, source: Path, version: str) -> int:
    if not has_archive_candidate("libc6"):
        fail("the apt indices of this machine hold no Debian packages (not even libc6): run "
             "apt-get update once, the Depends checks and the clean-install simulation read them")
        return 1
    arch = sh(["dpkg", "--print-architecture"]).stdout.strip()
    debs = {}
    for deb in sorted(out_dir.glob("*.deb")):
        name = sh(["dpkg-deb", "-f", deb, "Package"]).stdout.strip()
        debs[name] = deb
    if set(debs) != set(PACKAGES):
        fail(f"packages built: {sorted(debs)}, expected {sorted(PACKAGES)}")
    for package, deb in debs.items():
        if package not in PACKAGES:
            continue
        fields = {f: sh(["dpkg-deb", "-f", deb, f]).stdout.strip()
                  for f in ["Version", "Architecture", "Depends", "Description", "Maintainer"]}
        print(f"{package}: Depends: {fields['Depends']}")
        if fields["Version"] != version:
            fail(f"{deb.name}: Version {fields['Version']}, expected {version}")
        if fields["Architecture"] != arch:
            fail(f"{deb.name}: Architecture {fields['Architecture']}, expected {arch}")
        if not fields["Description"] or not fields["Maintainer"]:
            fail(f"{deb.name}: no Description or Maintainer")
        check_depends(package, fields["Depends"], version)
        check_contents(package, deb, source)
    if set(debs) >= set(PACKAGES):
        run_extracted(debs, version)
        simulate_clean_install(debs)
    print(f"{len(failures)} failures")
    return 1 if failures else 0


def main() -> int:
    if len(sys.argv) == 4 and sys.argv[1] == "build":
        return build(Path(sys.argv[2]).resolve(), Path(sys.argv[3]).resolve())
    if len(sys.argv) == 5 and sys.argv[1] == "check":
        return check(Path(sys.argv[2]), Path(sys.argv[3]), read_version(sys.argv[4]))
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
