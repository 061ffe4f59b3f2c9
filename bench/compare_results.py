"""Compare two ``results.json`` files of ``puu-pin study``: every number and every text, side by side.

Run: python bench/compare_results.py OLD/results.json NEW/results.json [IGNORED_PATH_PART ...]

Use it around a refactor or a speed-up: run the study before and after (``puu-pin study --quick
--out OLD`` on the old commit, ``--out NEW`` on the new one) and list what changed. Numbers are
compared exactly (NaN equals NaN); a path containing one of the ignored parts is left out. Exits 1
when anything differs.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any


def differences(old: Any, new: Any, path: str = "") -> list[tuple[str, str]]:
    """Every place where ``new`` differs from ``old``, as (JSON path, what differs)."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in sorted(set(old) | set(new), key=str):
            where = f"{path}/{key}"
            if key not in old or key not in new:
                out.append((where, "missing in " + ("old" if key not in old else "new")))
            else:
                out += differences(old[key], new[key], where)
        return out
    if isinstance(old, list) and isinstance(new, list):
        out = [(path, f"length {len(old)} vs {len(new)}")] if len(old) != len(new) else []
        for k, (a, b) in enumerate(zip(old, new, strict=False)):
            out += differences(a, b, f"{path}[{k}]")
        return out
    numbers = (int, float)
    if isinstance(old, numbers) and isinstance(new, numbers) and not isinstance(old, bool):
        if old == new or (math.isnan(old) and math.isnan(new)):
            return []
        relative = abs(old - new) / max(abs(old), abs(new), 1e-300)
        return [(path, f"{old!r} vs {new!r} (relative {relative:.2e})")]
    return [] if old == new else [(path, f"{old!r} vs {new!r}")]


def main(argv: list[str]) -> int:
    """Print the differences of two results files; 0 when there are none."""
    if len(argv) < 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    old, new = (json.loads(Path(p).read_text()) for p in argv[:2])
    found = [d for d in differences(old, new) if not any(part in d[0] for part in argv[2:])]
    print(f"{len(found)} differences")
    for where, what in found:
        print(f"  {where}: {what}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
