#!/usr/bin/env python3
"""Largest change of the Floquet exponents between two output trees of produce.sh, mode by mode.

Usage: compare_modes.py OLD_DIR NEW_DIR [--damping-below D]

For every point (sweep records in points.jsonl, point JSON files) each mode of the old tree
whose multiplier is not at round-off is matched to the nearest mode of the new tree (by the
exponent sigma + i omega, omega = 2 pi f), and the change of its damping (1/s) and frequency
(Hz) is recorded, absolute and relative to |sigma + i omega|. Modes that are heavily damped
(damping above D 1/s, default 20, the accuracy control's bound) are reported apart, as are
modes whose round-off flag or frequency resolution changed. For changes that reorder
floating-point operations (compare.py --relative for everything else).
"""
import json
import math
import os
import sys


def records(root):
    for d, _, files in os.walk(root):
        for name in files:
            path = os.path.join(d, name)
            rel = os.path.relpath(path, root)
            if name == "points.jsonl":
                with open(path) as f:
                    for line in f:
                        if line.strip():
                            r = json.loads(line)
                            modes = (r.get("outcome") or {}).get("modes")
                            if modes is not None:
                                yield (rel, r.get("case"), json.dumps(r.get("index"))), modes
            elif rel.startswith("point") and name.endswith(".json"):
                with open(path) as f:
                    r = json.load(f)
                if "modes" in r:
                    yield (rel,), r["modes"]


def exponent(m):
    return complex(m["damping_per_s"], 2 * math.pi * m["frequency_hz"])


def main():
    args = sys.argv[1:]
    bound = 20.0
    if "--damping-below" in args:
        i = args.index("--damping-below")
        bound = float(args[i + 1])
        del args[i:i + 2]
    old = dict(records(args[0]))
    new = dict(records(args[1]))
    worst = {"light": [0.0, 0.0, 0.0, None], "heavy": [0.0, 0.0, 0.0, None]}
    counts = {"light": 0, "heavy": 0, "roundoff_flag": 0, "resolution": 0, "points": 0,
              "missing": 0}
    for key, old_modes in old.items():
        new_modes = new.get(key)
        if new_modes is None:
            counts["missing"] += 1
            continue
        counts["points"] += 1
        for m in old_modes:
            if m.get("multiplier_at_roundoff"):
                continue
            z = exponent(m)
            n = min(new_modes, key=lambda c: abs(exponent(c) - z))
            if n.get("multiplier_at_roundoff"):
                counts["roundoff_flag"] += 1
                continue
            if n.get("frequency_resolution") != m.get("frequency_resolution"):
                counts["resolution"] += 1
            kind = "light" if abs(m["damping_per_s"]) <= bound else "heavy"
            counts[kind] += 1
            dd = abs(n["damping_per_s"] - m["damping_per_s"])
            df = abs(n["frequency_hz"] - m["frequency_hz"])
            rel = abs(exponent(n) - z) / max(abs(z), 1e-300)
            w = worst[kind]
            if dd > w[0]:
                w[0] = dd
            if df > w[1]:
                w[1] = df
            if rel > w[2]:
                w[2], w[3] = rel, (key, m.get("label"), m["damping_per_s"], m["frequency_hz"],
                                   n["damping_per_s"], n["frequency_hz"])
    print(f"{counts['points']} points compared ({counts['missing']} missing in the new tree)")
    for kind, title in (("light", f"|damping| <= {bound:g} 1/s"),
                        ("heavy", f"|damping| > {bound:g} 1/s")):
        dd, df, rel, where = worst[kind]
        print(f"{title}: {counts[kind]} modes; max |d damping| {dd:.3e} 1/s, "
              f"max |d frequency| {df:.3e} Hz, max relative change of the exponent {rel:.3e}")
        if where:
            print(f"    largest relative change at {where}")
    print(f"modes whose nearest new mode has its multiplier at round-off: {counts['roundoff_flag']}")
    print(f"modes whose frequency resolution kind changed: {counts['resolution']}")


if __name__ == "__main__":
    main()
