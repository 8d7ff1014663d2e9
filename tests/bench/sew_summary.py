#!/usr/bin/env python3
"""Tables of the sewing experiments (tests/bench/sew_experiments.sh) from the report folders."""
import os
import sys

import yaml

out, modes = sys.argv[1], sys.argv[2:]


def load(path):
    with open(path) as f:
        return yaml.safe_load(f)


punct = []
for i in range(1, 7):
    p = os.path.join(out, f"puncture-{i}", "report.yaml")
    if os.path.exists(p):
        a = load(p)["attempts"]
        punct.append((i, a[0] if a else None))
if punct:
    print("## Needle puncture (Table II poses)\n")
    print("| trial | punctured | puncture error (mm) | executor |")
    print("|---|---|---|---|")
    errs = []
    for i, a in punct:
        if a is None:
            print(f"| {i} | no attempt | | |")
            continue
        pe = a.get("puncture_error", 0) * 1e3 if a.get("punctured") else float("nan")
        if a.get("punctured"):
            errs.append(pe)
        print(f"| {i} | {a.get('punctured')} | {pe:.2f} | {a['exec_failure']} |")
    if errs:
        print(f"\nmean puncture error {sum(errs) / len(errs):.2f} mm over {len(errs)} punctures (paper: 0.48 mm)\n")

causes = ["needle handling", "stitch-stent missing", "needle-stent touching", "needle-thread entangling"]
print("## Sewing designs A-D (seed 7, one attempt per stitch)\n")
# success: the simulator's score of the stitch; of these, "cycle done": the executor also
# finished the cycle (hand-back and tension) without an execution failure.
print("| mode | design | attempts | success | rate | cycle done | size mean (mm) | size sd (mm) | size var (mm^2) | "
      + " | ".join(causes) + " | other | restarts |")
print("|---|---|---|---|---|---|---|---|---|" + "---|" * (len(causes) + 2))
demonstrated = set()  # the programs' demonstrated stitch sizes (m; compile measures them)
for mode in modes:
    tot = {"n": 0, "s": 0, "done": 0, "sizes": [], "c": {c: 0 for c in causes}, "other": 0}
    for d in "ABCD":
        # The design's grafts: MODE-D, then MODE-D-2, MODE-D-3, ... (sew_experiments.sh).
        dirs = [os.path.join(out, f"{mode}-{d}")]
        while os.path.exists(os.path.join(out, f"{mode}-{d}-{len(dirs) + 1}")):
            dirs.append(os.path.join(out, f"{mode}-{d}-{len(dirs) + 1}"))
        dirs = [x for x in dirs if os.path.exists(os.path.join(x, "report.yaml"))]
        if not dirs:
            continue
        reports = [load(os.path.join(x, "report.yaml")) for x in dirs]
        at = [a for r in reports for a in r["attempts"]]
        for r in reports:
            demonstrated.add(r.get("totals", {}).get("demonstrated_stitch_size"))
        n = len(at)
        s = sum(1 for a in at if a.get("success"))
        done = sum(1 for a in at if a.get("success") and a.get("completed"))
        sizes = [a["stitch_size"] * 1e3 for a in at if a.get("success")]
        fail = {c: sum(1 for a in at if not a.get("success") and a.get("cause") == c) for c in causes}
        other = n - s - sum(fail.values())
        mean = sum(sizes) / len(sizes) if sizes else float("nan")
        var = (sum((x - mean) ** 2 for x in sizes) / (len(sizes) - 1)) if len(sizes) > 1 else float("nan")
        rss = [os.path.join(x, "restarts") for x in dirs]
        restarts = str(sum(int(open(x).read().strip()) for x in rss)) if all(map(os.path.exists, rss)) else "?"
        label = d if len(dirs) == 1 else f"{d} ({len(dirs)} grafts)"
        print(f"| {mode} | {label} | {n} | {s} | {100 * s / max(n, 1):.0f} % | {done} | {mean:.2f} | {var ** 0.5:.2f} | {var:.3f} | "
              + " | ".join(str(fail[c]) for c in causes) + f" | {other} | {restarts} |")
        tot["n"] += n
        tot["s"] += s
        tot["done"] += done
        tot["sizes"] += sizes
        tot["other"] += other
        for c in causes:
            tot["c"][c] += fail[c]
    if tot["n"]:
        sz = tot["sizes"]
        mean = sum(sz) / len(sz) if sz else float("nan")
        var = (sum((x - mean) ** 2 for x in sz) / (len(sz) - 1)) if len(sz) > 1 else float("nan")
        print(f"| **{mode}** | all | {tot['n']} | {tot['s']} | **{100 * tot['s'] / tot['n']:.0f} %** | {tot['done']} | "
              f"{mean:.2f} | {var ** 0.5:.2f} | {var:.3f} | " + " | ".join(str(tot["c"][c]) for c in causes) + f" | {tot['other']} | |")
known = sorted(x for x in demonstrated if x)
if known:
    print("\nDemonstrated stitch (the programs', measured from the trials): "
          + ", ".join(f"{1e3 * x:.2f} mm" for x in known) + ".")
print("\nPaper: 79 % overall, stitch size 3.60 mm mean (4.10 mm demonstrated), variance 0.89 mm.")
