#!/usr/bin/env python3
"""Checks that an FMU's linux64 binary loads on old Linux systems and ships without debug info.

    python3 tools/check_fmu_portability.py target/fmu/AnimalGaits.fmu --max-glibc 2.17

The binary (binaries/linux64/<modelIdentifier>.so, or a shared library given directly) fails if
- a dynamic symbol or a version reference needs a GLIBC_x.y newer than --max-glibc, or GLIBC_PRIVATE
  (the dynamic loader refuses to load a library whose version references the system's glibc lacks);
- it has .debug_* / .zdebug_* sections (debug info belongs in the build tree, not in the FMU).
Needs objdump (Debian package binutils). Exits 1 with the reasons, 0 with a one-line summary.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree

GLIBC_VERSION = re.compile(r"\bGLIBC_(\d+(?:\.\d+)+|PRIVATE)\b")
DEBUG_SECTION = re.compile(r"^\s*\d+\s+(\.z?debug_\S+)", re.MULTILINE)


def parse_version(text: str) -> tuple[int, ...]:
    return tuple(int(part) for part in text.split("."))


def objdump(flag: str, binary: Path) -> str:
    run = subprocess.run(["objdump", flag, str(binary)], capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f"objdump {flag} {binary} failed: {run.stderr.strip()}")
    return run.stdout


def glibc_versions(binary: Path) -> dict[str, set[str]]:
    """Every GLIBC_* version the binary names, with where: 'symbol <name>' (objdump -T) or
    'version reference' (objdump -p, the list the loader checks)."""
    found: dict[str, set[str]] = {}
    for line in objdump("-T", binary).splitlines():
        for version in GLIBC_VERSION.findall(line):
            found.setdefault(version, set()).add(f"symbol {line.split()[-1]}")
    private = objdump("-p", binary)
    references = private.split("Version References:", 1)[1] if "Version References:" in private else ""
    for version in GLIBC_VERSION.findall(references):
        found.setdefault(version, set()).add("version reference")
    return found


def check_binary(binary: Path, max_glibc: str) -> list[str]:
    problems = []
    header = objdump("-f", binary)
    if "elf64-x86-64" not in header:
        problems.append(f"{binary.name} is not an x86-64 ELF file: {header.strip()}")
    versions = glibc_versions(binary)
    if not versions:
        problems.append(f"{binary.name} names no GLIBC_* version at all: objdump's output was not understood")
    limit = parse_version(max_glibc)
    for version, where in sorted(versions.items()):
        if version == "PRIVATE" or parse_version(version) > limit:
            sample = ", ".join(sorted(where)[:5])
            problems.append(f"GLIBC_{version} > {max_glibc}: {sample}")
    debug_sections = DEBUG_SECTION.findall(objdump("-h", binary))
    if debug_sections:
        problems.append(f"debug info sections: {', '.join(debug_sections)}")
    return problems


def max_version(binary: Path) -> str:
    numbered = [v for v in glibc_versions(binary) if v != "PRIVATE"]
    return max(numbered, key=parse_version) if numbered else "none"


def binary_in_fmu(fmu: Path, into: Path) -> Path:
    with zipfile.ZipFile(fmu) as archive:
        description = ElementTree.fromstring(archive.read("modelDescription.xml"))
        cosimulation = description.find("CoSimulation")
        if cosimulation is None:
            raise SystemExit(f"{fmu}: modelDescription.xml has no CoSimulation element")
        member = f"binaries/linux64/{cosimulation.get('modelIdentifier')}.so"
        if member not in archive.namelist():
            raise SystemExit(f"{fmu} has no {member}")
        return Path(archive.extract(member, into))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("path", type=Path, help="an .fmu, or a shared library")
    parser.add_argument("--max-glibc", default="2.17", help="the oldest glibc the binary must load on")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        binary = binary_in_fmu(args.path, Path(tmp)) if args.path.suffix == ".fmu" else args.path
        problems = check_binary(binary, args.max_glibc)
        summary = (f"{args.path}: {binary.name}, {binary.stat().st_size} bytes, "
                   f"highest GLIBC version {max_version(binary)}")
    if problems:
        print(f"{summary}; not portable:", file=sys.stderr)
        for problem in problems:
            print(f"  {problem}", file=sys.stderr)
        return 1
    print(f"{summary} (<= {args.max_glibc}), no debug sections")
    return 0


if __name__ == "__main__":
    sys.exit(main())
