#!/usr/bin/python3
"""check_headers.py [BUILD_DIR]: every project header compiles on its own (issue #9), as the
first include of a translation unit of its own, with the flags the build uses. Headers that
lean on an include above them in some .cpp fail here. Exits 1 naming each failing header.

The flags come from BUILD_DIR/compile_commands.json (default: build): the union of every
translation unit's -I, -isystem and -D, so a header sees what its own library sees."""
import json
import os
import pathlib
import shlex
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
FOLDERS = ["host", "agent", "scheduler", "shaders"]


def flags(build):
    seen, out = set(), []
    for entry in json.loads((build / "compile_commands.json").read_text()):
        args = entry.get("arguments") or shlex.split(entry["command"])
        compiler = args[0]
        i = 1
        while i < len(args):
            a = args[i]
            pair = None
            if a in ("-I", "-isystem", "-D") and i + 1 < len(args):
                pair = (a, args[i + 1])
                i += 1
            elif a.startswith(("-I", "-D")) or a.startswith("-std="):
                pair = (a,)
            if pair and pair not in seen:
                seen.add(pair)
                out.extend(pair)
            i += 1
    return compiler, out


def headers():
    for folder in FOLDERS:
        for h in sorted((ROOT / folder).rglob("*.h")):
            yield h.relative_to(ROOT).as_posix()


def main():
    build = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ROOT / "build").resolve()
    compiler, extra = flags(build)
    work = pathlib.Path(tempfile.mkdtemp(prefix="brickcast-headers."))

    def check(header):
        tu = work / (header.replace("/", "__") + ".cpp")
        tu.write_text(f'#include "{header}"\n')
        r = subprocess.run([compiler, *extra, "-Wall", "-Wextra", "-Werror", "-fsyntax-only", str(tu)],
                           cwd=ROOT, capture_output=True, text=True)
        tu.unlink()
        return header, r.returncode, r.stderr

    hs = list(headers())
    bad = []
    with ThreadPoolExecutor(max_workers=int(os.environ.get("JOBS", "2"))) as pool:
        for header, rc, err in pool.map(check, hs):
            if rc != 0:
                bad.append(header)
                print(f"{header}: does not compile on its own\n{err.strip()}\n")
    work.rmdir()
    print(f"check_headers: {len(hs) - len(bad)} of {len(hs)} headers compile on their own")
    sys.exit(1 if bad else 0)


main()
