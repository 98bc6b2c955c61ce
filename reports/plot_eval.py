#!/usr/bin/python3
"""Plots of an `inspectmap eval` output folder (matplotlib, Agg backend).

Usage: /usr/bin/python3 reports/plot_eval.py DIR

Reads DIR/pose_errors.csv and DIR/rpe_errors.csv (written by inspectmap eval) and
writes DIR/plots/{trajectory_top,trajectory_side,error_colour,error_time,rpe_box}.png,
each to a temporary name first and renamed when complete. Exit code 3 (with a last
line saying what is missing) when numpy or matplotlib cannot be imported, 2 on bad
arguments or input.
"""
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover - depends on the interpreter
    print(f"matplotlib or numpy missing for {sys.executable}: {e}", file=sys.stderr)
    sys.exit(3)


def read_csv(path):
    """Columns of a numeric CSV with a header line, as a dict of numpy arrays."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.size == 0:
        return {}
    return {name: data[:, k] for k, name in enumerate(header)}


def read_rpe_unit(config_path):
    """rpe_unit from the effective config.yaml (no YAML module needed)."""
    try:
        with open(config_path) as f:
            for line in f:
                if line.startswith("rpe_unit:"):
                    return line.split(":", 1)[1].split("#")[0].strip().strip('"')
    except OSError:
        pass
    return ""


def save(fig, path):
    tmp = f"{path}.tmp-{os.getpid()}.png"
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def trajectory_plot(t, ref, est, axes, labels, path, title):
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    ax.plot(ref[:, axes[0]], ref[:, axes[1]], "-", color="0.3", lw=1.5, label="reference")
    ax.plot(est[:, axes[0]], est[:, axes[1]], "-", color="tab:blue", lw=1.2, label="estimate (aligned)")
    ax.plot(ref[0, axes[0]], ref[0, axes[1]], "o", color="tab:green", label="start")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title)
    save(fig, path)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = argv[1]
    poses = read_csv(os.path.join(out, "pose_errors.csv"))
    if not poses:
        print("pose_errors.csv has no rows", file=sys.stderr)
        return 2
    t = poses["t_s"] - poses["t_s"][0]
    ref = np.stack([poses["ref_x"], poses["ref_y"], poses["ref_z"]], axis=1)
    est = np.stack([poses["est_x"], poses["est_y"], poses["est_z"]], axis=1)
    err = poses["trans_error_m"]
    rot = poses["rot_error_deg"]
    plots = os.path.join(out, "plots")
    os.makedirs(plots, exist_ok=True)

    trajectory_plot(t, ref, est, (0, 1), ("x [m]", "y [m]"),
                    os.path.join(plots, "trajectory_top.png"), "Top view")
    trajectory_plot(t, ref, est, (0, 2), ("x [m]", "z [m]"),
                    os.path.join(plots, "trajectory_side.png"), "Side view")

    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    ax.plot(ref[:, 0], ref[:, 1], "--", color="0.6", lw=1, label="reference")
    sc = ax.scatter(est[:, 0], est[:, 1], c=err, cmap="viridis", s=8, label="estimate")
    fig.colorbar(sc, ax=ax, label="ATE [m]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Translation error along the path")
    save(fig, os.path.join(plots, "error_colour.png"))

    fig, ax1 = plt.subplots(figsize=(7.5, 3.6))
    ax1.plot(t, err, color="tab:blue", lw=1, label="translation")
    ax1.axhline(np.sqrt(np.mean(err ** 2)), color="tab:blue", ls="--", lw=0.8, label="rmse")
    ax1.set_xlabel("time [s]")
    ax1.set_ylabel("ATE translation [m]", color="tab:blue")
    ax2 = ax1.twinx()
    ax2.plot(t, rot, color="tab:red", lw=0.8, alpha=0.7)
    ax2.set_ylabel("ATE rotation [deg]", color="tab:red")
    ax1.grid(True, alpha=0.3)
    ax1.legend(loc="upper left", fontsize=8)
    ax1.set_title("Absolute error over time")
    save(fig, os.path.join(plots, "error_time.png"))

    rpe_path = os.path.join(out, "rpe_errors.csv")
    rows = read_csv(rpe_path) if os.path.exists(rpe_path) else {}
    unit = read_rpe_unit(os.path.join(out, "config.yaml"))
    groups = {}
    if rows:
        for delta in dict.fromkeys(rows["delta"].tolist()):  # file order
            sel = rows["delta"] == delta
            groups[f"{delta:g} {unit}"] = (rows["trans_error_m"][sel], rows["rot_error_deg"][sel])
    if groups:
        labels = list(groups)
        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.8))
        a.boxplot([groups[k][0] for k in labels], labels=labels, showfliers=False)
        a.set_ylabel("RPE translation [m]")
        b.boxplot([groups[k][1] for k in labels], labels=labels, showfliers=False)
        b.set_ylabel("RPE rotation [deg]")
        for axis in (a, b):
            axis.grid(True, alpha=0.3)
            axis.tick_params(axis="x", labelrotation=30)
        fig.suptitle("Relative pose error per delta")
        save(fig, os.path.join(plots, "rpe_box.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
