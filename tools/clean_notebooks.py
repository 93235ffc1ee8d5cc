#!/usr/bin/env python3
"""Strip outputs, execution counts and widget state from notebooks, in place.

usage: python tools/clean_notebooks.py [PATH ...]   (folders or .ipynb files)
"""
import json
import sys
from pathlib import Path


def clean(nb: dict) -> dict:
    nb.get("metadata", {}).pop("widgets", None)
    for cell in nb.get("cells", []):
        if cell.get("cell_type") == "code":
            cell["outputs"] = []
            cell["execution_count"] = None
        cell.get("metadata", {}).pop("execution", None)
    return nb


def main(paths):
    files = []
    for p in map(Path, paths or ["."]):
        files += [p] if p.suffix == ".ipynb" else sorted(p.rglob("*.ipynb"))
    for f in files:
        if ".ipynb_checkpoints" in f.parts:
            continue
        text = f.read_text(encoding="utf-8")
        new = json.dumps(clean(json.loads(text)), indent=1, sort_keys=True, ensure_ascii=False) + "\n"
        if new != text:
            f.write_text(new, encoding="utf-8")
            print(f"cleaned {f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
