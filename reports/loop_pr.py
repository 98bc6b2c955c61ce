#!/usr/bin/python3
"""Precision-recall of the raw bag-of-words score of an `inspectmap refine` folder.

Usage: /usr/bin/python3 reports/loop_pr.py DIR [DIR ...] [--out OUT]

Reads DIR/bow_scores.csv (each query keyframe's five best raw scores among the earlier,
non-covisible keyframes, labelled with --ground-truth: gt_revisit 1 within 1 m / 30 deg)
and, as the seed's 4.3, sweeps a threshold over the raw score: a pair above it is a
detection; precision = true detections / detections, recall = true pairs detected / true
pairs. Writes OUT/loop_pr.csv (threshold, precision, recall) and, when matplotlib
imports, OUT/loop_pr.png (OUT defaults to the first DIR), each to a temporary name
first. Prints the recall at 100 % precision. Exit code 2 on bad input.
"""
import csv
import os
import sys


def read_scores(d):
    path = os.path.join(d, "bow_scores.csv")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print(f"error: {path}: {e.strerror}", file=sys.stderr)
        sys.exit(2)
    out = []
    for n, r in enumerate(rows, start=2):
        try:
            label = int(r["gt_revisit"])
            score = float(r["score"])
        except (KeyError, ValueError):
            print(f"error: {path}:{n}: needs numeric score and gt_revisit columns", file=sys.stderr)
            sys.exit(2)
        if label < 0:
            print(f"error: {path}:{n}: no ground-truth label (run refine with --ground-truth)", file=sys.stderr)
            sys.exit(2)
        out.append((score, label))
    return out


def main(argv):
    args, out = [], None
    i = 0
    while i < len(argv):
        if argv[i] == "--out" and i + 1 < len(argv):
            out = argv[i + 1]
            i += 2
        else:
            args.append(argv[i])
            i += 1
    if not args:
        print(__doc__, file=sys.stderr)
        return 2
    pairs = [p for d in args for p in read_scores(d)]
    out = out or args[0]
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        print(f"error: {out}: cannot create the output folder: {e.strerror}", file=sys.stderr)
        return 2
    positives = sum(l for _, l in pairs)
    thresholds = sorted({s for s, _ in pairs}, reverse=True)
    curve = []
    for t in thresholds:
        det = [l for s, l in pairs if s >= t]
        tp = sum(det)
        curve.append((t, tp / len(det), tp / positives if positives else 0.0))
    best = max((r for _, p, r in curve if p >= 1.0), default=0.0)
    tmp = os.path.join(out, "loop_pr.csv.tmp")
    with open(tmp, "w") as f:
        f.write("threshold,precision,recall\n")
        for t, p, r in curve:
            f.write(f"{t:.6f},{p:.4f},{r:.4f}\n")
    os.replace(tmp, os.path.join(out, "loop_pr.csv"))
    print(f"{len(pairs)} scored pairs, {positives} true revisits; recall at 100 % precision: {best:.3f}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return 0
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot([r for _, _, r in curve], [p for _, p, _ in curve], "-")
    ax.set_xlabel("recall")
    ax.set_ylabel("precision")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.set_title("raw BoW score")
    ax.grid(True, alpha=0.3)
    tmp = os.path.join(out, "loop_pr.tmp.png")
    fig.savefig(tmp, dpi=100)
    os.replace(tmp, os.path.join(out, "loop_pr.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
