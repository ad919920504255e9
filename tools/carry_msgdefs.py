#!/usr/bin/env python3
"""Write the message definitions drill_sim_ros carries from the installed ROS 2 Jazzy ones.

    python tools/carry_msgdefs.py           # rewrite drill_sim_ros/bag/definitions
    python tools/carry_msgdefs.py --check   # exit 1 if the carried copy differs

The carried types are the ones the simulator writes (``drill_sim_ros.topics``) and every
type they nest. For each, ``share/<pkg>/msg/<Type>.msg`` and ``<Type>.json`` (text and
RIHS01 type hash) are copied byte for byte from the first prefix of ``AMENT_PREFIX_PATH``
(or ``sys.prefix``: the dev venv's ROS wheels) that has them, into
``drill_sim_ros/bag/definitions/<pkg>/msg/``; ``definitions/sources.json`` names the
version and license of each package copied from.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path

from drill_sim_ros import catalogue
from drill_sim_ros.bag import msgdefs

ROOTS = (catalogue.FLOAT64, catalogue.JOINT_STATE, catalogue.CLOCK)
SUFFIXES = (".msg", ".json")


def closure(roots=ROOTS) -> list[str]:
    """``roots`` and every type they nest, as sorted ``pkg/msg/Type``, from installed text."""
    todo, seen = [msgdefs.short_type(r) for r in roots], set()
    while todo:
        short = todo.pop()
        if short in seen:
            continue
        seen.add(short)
        pkg, _ = msgdefs.normalize_type(short)
        todo += msgdefs.referenced_types(pkg, _installed(short, ".msg").read_text("utf-8"))
    return sorted("{}/msg/{}".format(*msgdefs.normalize_type(s)) for s in seen)


def _installed(type_name: str, suffix: str) -> Path:
    path = msgdefs.installed_file(type_name, suffix)
    if path is None:
        sys.exit(f"carry_msgdefs: {type_name}{suffix} is not installed (install the "
                 f"ros extra: pip install -e '.[ros]', or source ROS 2 Jazzy)")
    return path


def _package_info(pkg: str, msg_file: Path) -> dict[str, str]:
    """Version and license from ``share/<pkg>/package.xml`` beside the msg folder."""
    manifest = msg_file.parent.parent / "package.xml"
    text = manifest.read_text("utf-8") if manifest.is_file() else ""
    info = {}
    for key in ("version", "license"):
        match = re.search(rf"<{key}>([^<]*)</{key}>", text)
        info[key] = match.group(1).strip() if match else "unknown"
    return info


def differences(types: list[str]) -> list[str]:
    """One line per carried file that is missing, extra or not the installed bytes."""
    out = []
    want = {f"{t}{s}" for t in types for s in SUFFIXES}
    have = {f"{p.parent.parent.name}/msg/{p.name}" for s in SUFFIXES
            for p in msgdefs.CARRIED.glob(f"*/msg/*{s}")}
    out += [f"extra carried file {name}" for name in sorted(have - want)]
    for type_name in types:
        pkg, name = msgdefs.normalize_type(type_name)
        for suffix in SUFFIXES:
            carried = msgdefs.CARRIED / pkg / "msg" / f"{name}{suffix}"
            installed = _installed(type_name, suffix)
            if not carried.is_file():
                out.append(f"missing carried file {carried.relative_to(msgdefs.CARRIED)}")
            elif carried.read_bytes() != installed.read_bytes():
                out.append(f"{carried.relative_to(msgdefs.CARRIED)} differs from {installed}")
    return out


def write(types: list[str]) -> None:
    """Replace the carried folder with copies of ``types`` and their sources."""
    for old in msgdefs.CARRIED.glob("*/msg"):
        shutil.rmtree(old.parent)
    sources = {}
    for type_name in types:
        pkg, name = msgdefs.normalize_type(type_name)
        folder = msgdefs.CARRIED / pkg / "msg"
        folder.mkdir(parents=True, exist_ok=True)
        for suffix in SUFFIXES:
            shutil.copyfile(_installed(type_name, suffix), folder / f"{name}{suffix}")
        sources[pkg] = _package_info(pkg, _installed(type_name, ".msg"))
    (msgdefs.CARRIED / "sources.json").write_text(
        json.dumps(dict(sorted(sources.items())), indent=2) + "\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="compare the carried copy with the installed one; exit 1 if "
                             "they differ")
    args = parser.parse_args(argv)
    types = closure()
    if args.check:
        diffs = differences(types)
        for line in diffs:
            print(line, file=sys.stderr)
        return 1 if diffs else 0
    write(types)
    print(f"carried {len(types)} types into {msgdefs.CARRIED}: {', '.join(types)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
