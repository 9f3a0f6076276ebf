#!/usr/bin/env python3
"""The layering of master/ (docs/architecture.md), checked on the sources.

Every `#include "sinew/master/FOLDER/..."` (and every private include of a
folder, "FOLDER/...") in master/src/X/ or master/include/sinew/master/X/ must
point at X itself or at a folder the table below lets X use: arrows run
downward only. common/, worker/, tasks/, proto/ and python/ (the Python
package's C++ core) include nothing of the master. In master/, only dispatch/ includes ZeroMQ, only dashboard/ the HTTP
server, only app/ CLI11; and only run/RunFiles.hpp and study/StudyFiles.hpp
name a run's or a study's files.

    tests/layering/check_layers.py [SOURCE_DIR]

Prints one line per violation (file:line: what) and exits 1 if there is any.
"""

import pathlib
import re
import sys

# Each folder, and the folders it may include (besides itself, common/ and
# proto/). The table is the map's arrows; keep it and docs/architecture.md
# in step.
ALLOWED = {
    "app": {"dashboard", "dispatch", "study", "analysis", "report", "run", "evolution", "pool",
            "stats"},
    "dashboard": {"report", "study", "run", "evolution", "pool", "stats"},
    "dispatch": {"pool"},
    "study": {"run", "evolution", "pool", "stats"},
    "analysis": {"run", "evolution", "pool", "stats"},
    "report": {"study", "run", "evolution", "pool", "stats"},
    "run": {"evolution", "pool", "stats"},
    "evolution": set(),
    "pool": set(),
    "stats": set(),
}

# Libraries only one folder may include: (pattern of the include, the folder).
ONLY = [
    (re.compile(r"^<zmq(\.h|\.hpp|_addon\.hpp)>$"), "dispatch"),
    (re.compile(r"^<httplib\.h>$"), "dashboard"),
    (re.compile(r"^<CLI/"), "app"),
]

# The names of a run's and a study's files, and the only files that may
# spell them as a string of their own.
FILE_NAMES = ["config.yaml", "checkpoint.pb", "generations.csv", "species.csv", "timings.csv",
              "failures.csv", "individuals.csv", "best.json", "solver.json", "calibration.json",
              "replay.json", "summary.csv", "curves.csv", "comparison.md", "plan.yaml",
              "pool.csv"]
NAMERS = {"master/include/sinew/master/run/RunFiles.hpp",
          "master/include/sinew/master/study/StudyFiles.hpp"}

INCLUDE = re.compile(r'^\s*#\s*include\s+([<"][^>"]+[>"])')


def folder_of(rel):
    parts = rel.parts
    if parts[:2] == ("master", "src") and len(parts) > 3:
        return parts[2]
    if parts[:4] == ("master", "include", "sinew", "master") and len(parts) > 5:
        return parts[4]
    return None


def target_of(include):
    name = include[1:-1]
    m = re.match(r"sinew/master/([^/]+)/", name)
    if m:
        return m.group(1)
    m = re.match(r"([^/]+)/", name)
    if include.startswith('"') and m and m.group(1) in ALLOWED:
        return m.group(1)  # a folder's private header, "report/Page.hpp"
    return None


def check(root):
    problems = []
    sources = [p for p in root.rglob("*") if p.suffix in (".cpp", ".hpp", ".h", ".cc")]
    for path in sorted(sources):
        rel = path.relative_to(root)
        top = rel.parts[0]
        if top not in ("master", "common", "worker", "tasks", "proto", "python"):
            continue
        folder = folder_of(rel) if top == "master" else None
        text = path.read_text(errors="replace")
        for number, line in enumerate(text.splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            include = m.group(1)
            where = f"{rel}:{number}"
            if top != "master":
                if include.startswith('"sinew/master/'):
                    problems.append(f"{where}: {top}/ includes the master ({include})")
                continue
            target = target_of(include)
            if folder is not None and target is not None and target != folder:
                if target not in ALLOWED.get(folder, set()):
                    problems.append(f"{where}: {folder}/ includes {target}/ ({include}), an arrow "
                                    f"not in the map (docs/architecture.md)")
            for pattern, owner in ONLY:
                if pattern.match(include) and folder != owner:
                    problems.append(f"{where}: {include} outside {owner}/")
        if top == "master" and str(rel) not in NAMERS:
            for name in FILE_NAMES:
                for m in re.finditer(r'"' + re.escape(name) + r'"', text):
                    number = text.count("\n", 0, m.start()) + 1
                    problems.append(f"{rel}:{number}: names the file \"{name}\" (use RunFiles or "
                                    f"StudyFiles)")
    return problems


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                        pathlib.Path(__file__).resolve().parents[2])
    if not (root / "master" / "src").is_dir():
        print(f"check_layers: {root} is not a Sinew checkout (no master/src)", file=sys.stderr)
        return 2
    problems = check(root)
    for p in problems:
        print(p)
    folders = sorted(d.name for d in (root / "master" / "src").iterdir() if d.is_dir())
    unknown = [f for f in folders if f not in ALLOWED]
    for f in unknown:
        print(f"master/src/{f}/: a folder the map does not know (add it to ALLOWED)")
    if problems or unknown:
        print(f"check_layers: {len(problems) + len(unknown)} problem(s)", file=sys.stderr)
        return 1
    print(f"check_layers: {len(folders)} folders, every include on an arrow of the map")
    return 0


if __name__ == "__main__":
    sys.exit(main())
