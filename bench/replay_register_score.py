#!/usr/bin/env python3
"""Replays candidate scores of the refined registration hypotheses (docs/benchmarks.md, "The score:
free space, the ICP fit and the votes").

Input: the JSON lines of `eval_register_clutter --hypotheses FILE` and of
`POSE6D_DUMP=FILE eval_register_lmo` (bench/hypothesis_dump.hpp): every one of the first 20 refined
hypotheses of every target, with its votes, ICP report, ADD(-S) / d and the depth check's counts
[front, unknown, occluded, violation, outline, agree] at four settings (t: the defaults, l: a 1 cm
tolerance floor, t4 / l4: a 4-pixel outline window). For each score, the best-scoring of the first
10 hypotheses (earlier rank on ties, as register_object's stable sort) is the target's pose; printed:
the recall (ADD(-S) < 0.1 d) of the targets more than half visible, the ROC AUC of the winners'
scores (correct against wrong; visib > 0.5 / visib >= 0.1) and, for the LM-O file, the objects found.

Usage: /usr/bin/python3 bench/replay_register_score.py --clutter h0.jsonl h1.jsonl ... [--lmo lmo.jsonl]
"""
import argparse
import collections
import json

import numpy as np

FRONT, UNKNOWN, OCCLUDED, VIOLATION, OUTLINE, AGREE = range(6)


def load(files):
    targets = collections.defaultdict(list)
    for name in files:
        with open(name) as f:
            for line in f:
                h = json.loads(line)
                targets[(name, h["frame"], h["obj_id"])].append(h)
    return targets


def auc(right, wrong):
    if not right or not wrong:
        return float("nan")
    r = np.array(right)[:, None]
    w = np.array(wrong)[None, :]
    return ((r > w).sum() + 0.5 * (r == w).sum()) / (r.size * w.size)


def replay(targets, score, refined=10):
    found, half, right, wrong, right_all, wrong_all, objects = 0, 0, [], [], [], [], []
    for hyps in targets.values():
        visib = hyps[0]["visib"]
        if visib < 0.1:
            continue
        top = max((h["votes"] for h in hyps if h["rank"] < refined), default=0.0)
        ok = sorted((h for h in hyps if h["rank"] < refined and h["ok"]), key=lambda h: h["rank"])
        if not ok:
            half += visib > 0.5
            continue
        best = max(ok, key=lambda h: score(h, top))
        s, correct = score(best, top), best["add_rel"] < 0.1
        (right_all if correct else wrong_all).append(s)
        if visib > 0.5:
            half += 1
            found += correct
            (right if correct else wrong).append(s)
            if correct:
                objects.append(best["obj_id"])
    return found, half, auc(right, wrong), auc(right_all, wrong_all), sorted(objects)


def icp(h):
    return h["inliers"] * (1.0 - h["rms_m"] / 0.01)  # RegisterParams::score_residual, the last ICP level's 1 cm


def free(h, setting="t", outline_counts=False):
    c = h[setting]
    judged = c[AGREE] + c[VIOLATION] + (c[OUTLINE] if outline_counts else 0)
    return c[AGREE] / judged if judged else 0.0


SCORES = [
    ("icp (before)", lambda h, top: icp(h), 10),
    ("votes alone", lambda h, top: h["votes"], 10),
    ("free alone", lambda h, top: free(h), 10),
    ("free^16 x icp x votes^0.5", lambda h, top: free(h) ** 16 * icp(h) * (h["votes"] / top) ** 0.5, 10),
    ("free^8 x icp x votes^0.5 (chosen)", lambda h, top: free(h) ** 8 * icp(h) * (h["votes"] / top) ** 0.5, 10),
    ("the same without votes", lambda h, top: free(h) ** 8 * icp(h), 10),
    ("the same without icp", lambda h, top: free(h) ** 8 * (h["votes"] / top) ** 0.5, 10),
    ("icp x votes^0.5 (no free)", lambda h, top: icp(h) * (h["votes"] / top) ** 0.5, 10),
    ("outline counted as violations",
     lambda h, top: free(h, outline_counts=True) ** 8 * icp(h) * (h["votes"] / top) ** 0.5, 10),
    ("outline window 4 px", lambda h, top: free(h, "t4") ** 8 * icp(h) * (h["votes"] / top) ** 0.5, 10),
    ("tolerance floor 1 cm", lambda h, top: free(h, "l") ** 8 * icp(h) * (h["votes"] / top) ** 0.5, 10),
    ("chosen, 15 refined", lambda h, top: free(h) ** 8 * icp(h) * (h["votes"] / top) ** 0.5, 15),
    ("chosen, 20 refined", lambda h, top: free(h) ** 8 * icp(h) * (h["votes"] / top) ** 0.5, 20),
]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--clutter", nargs="+", required=True)
    parser.add_argument("--lmo")
    args = parser.parse_args()
    clutter = load(args.clutter)
    lmo = load([args.lmo]) if args.lmo else None
    print("| score | recall | AUC visib > 0.5 / >= 0.1 | LM-O found |")
    print("|---|---|---|---|")
    for name, score, refined in SCORES:
        f, n, a, a_all, _ = replay(clutter, score, refined)
        lmo_text = ""
        if lmo:
            lf, ln, _, _, objects = replay(lmo, score, refined)
            lmo_text = f"{lf} / {ln} {objects}"
        print(f"| {name} | {f / n:.3f} ({f} / {n}) | {a:.3f} / {a_all:.3f} | {lmo_text} |")


if __name__ == "__main__":
    main()
