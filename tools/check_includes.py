#!/usr/bin/python3
"""check_includes.py [ROOT]: the dependency direction of docs/architecture (README "Layout"),
checked on every project #include. Exits 1 listing each forbidden edge (file:line -> header).

A folder may include only the folders named for it below (and itself). Applications
(host/cli, tools, tests) may include anything."""
import pathlib
import re
import sys

# Folder -> the project folders its files may include (besides itself and host/error.h).
ALLOWED = {
    "scheduler": [],
    "host/io": [],
    "host/volume": ["host/io"],
    "host/scene": ["host/io", "host/volume", "host/render"],
    "host/render": ["host/io", "host/volume", "host/scene", "scheduler"],
    "host/composite": ["host/io", "host/volume", "host/scene", "host/render"],
    "host/vulkan": ["host/io", "host/volume", "host/scene", "host/render", "host/composite", "host/frame", "shaders", "scheduler"],
    "host/frame": ["host/io", "host/volume", "host/scene", "host/render", "host/composite", "host/vulkan", "scheduler"],
    "host/image_io": ["host/io", "host/volume", "host/scene", "host/render"],
    "host/protocol": ["host/io", "host/volume", "host/scene", "host/render", "host/frame"],
    "host/manager": ["host/io", "host/volume", "host/scene", "host/render", "host/composite", "host/vulkan", "host/frame",
                     "host/protocol", "scheduler"],
    "agent": ["host/io", "host/volume", "host/scene", "host/render", "host/composite", "host/vulkan", "host/frame",
              "host/protocol", "shaders", "scheduler"],
    "host/serve": ["host/io", "host/volume", "host/scene", "host/render", "host/composite", "host/vulkan", "host/frame",
                   "host/image_io", "host/protocol", "host/manager", "host/study", "scheduler"],
    "host/study": ["host/io", "host/volume", "host/scene", "host/render", "host/composite", "host/vulkan", "host/frame",
                   "host/image_io", "agent", "scheduler"],
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def owner(path):
    best = None
    for folder in ALLOWED:
        if path == folder or path.startswith(folder + "/"):
            if best is None or len(folder) > len(best):
                best = folder
    return best


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    bad = []
    for f in sorted(list(root.glob("host/**/*")) + list(root.glob("agent/**/*")) + list(root.glob("scheduler/**/*"))):
        if f.suffix not in (".h", ".cpp", ".hpp") or not f.is_file():
            continue
        rel = f.relative_to(root).as_posix()
        src = owner(rel)
        if src is None:
            continue  # an application (host/cli)
        for n, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m or m.group(1) == "host/error.h" and not src == "scheduler":
                continue
            target = m.group(1)
            if "/" not in target or not (root / target).exists():
                continue  # a header next to the file, or a system one
            dst = owner(target) or target.split("/")[0]
            if dst != src and dst not in ALLOWED[src]:
                bad.append(f"{rel}:{n}: {src} may not include {target}")
    for b in bad:
        print(b)
    print(f"check_includes: {len(bad)} forbidden include(s)")
    sys.exit(1 if bad else 0)


main()
