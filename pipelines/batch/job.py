"""The jobs of the batch workflow (Snakefile beside this file), run in the batch folder.

  job.py simulate batch.json DS         inspectmap simulate into data/DS
  job.py run batch.json DS SYS K        inspectmap run of SYS's pipeline on DS into
                                        runs/DS/SYS/runK; its status (exit code, seconds)
                                        in runs/DS/SYS/runK.status.json; exits 0 even
                                        when the run fails (the row says so)
  job.py compare batch.json             references/ + inspectmap compare into compare/
  job.py report batch.json              report/index.html: the compare table, per-system
                                        summaries, plots, every run's status and time
"""
import csv
import html
import json
import os
import shutil
import subprocess
import sys
import time


def load(path):
    with open(path) as f:
        return json.load(f)


def dataset_path(cfg, name):
    d = next(x for x in cfg["datasets"] if x["name"] == name)
    return d["path"] or os.path.abspath(os.path.join("data", name))


def reference_path(cfg, name):
    d = next(x for x in cfg["datasets"] if x["name"] == name)
    ref = d["reference"]
    if ":/" in ref or os.path.isabs(ref):
        return ref
    return os.path.join(dataset_path(cfg, name), ref)


def write_json(path, value):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(value, f, indent=2)
    os.replace(tmp, path)


def simulate(cfg, name):
    d = next(x for x in cfg["datasets"] if x["name"] == name)
    out = os.path.join("data", name)
    cmd = [cfg["inspectmap"], "simulate", "--scenario", d["simulate"], "--out", out, "--quiet", "--force"]
    if d["duration_s"]:
        cmd += ["--duration", str(d["duration_s"])]
    for kv in d.get("set", []):
        cmd += ["--set", kv]
    print(" ".join(cmd), flush=True)
    start = time.time()
    subprocess.run(cmd, check=True)
    write_json(os.path.join("data", name + ".status.json"),
               {"dataset": name, "seconds": time.time() - start, "command": cmd})
    open(os.path.join(out, ".complete"), "w").close()


def run(cfg, ds, sysname, k):
    s = next(x for x in cfg["systems"] if x["name"] == sysname)
    out = os.path.join("runs", ds, sysname, "run" + k)
    cmd = [cfg["inspectmap"], "run", s["pipeline"], "--dataset", dataset_path(cfg, ds), "--out", out]
    for kv in s["set"]:
        cmd += ["--set", kv]
    if "reference=" not in " ".join(s["set"]):
        cmd += ["--set", "reference=" + reference_path(cfg, ds)] if pipeline_has(s["pipeline"], "reference") else []
    print(" ".join(cmd), flush=True)
    start = time.time()
    rc = subprocess.call(cmd)
    end = time.time()
    traj = os.path.join(out, s["trajectory"])
    write_json(out + ".status.json", {
        "dataset": ds, "system": sysname, "repeat": int(k), "exit": rc,
        "ok": rc == 0 and os.path.isfile(traj), "seconds": end - start, "start": start, "end": end,
        "command": cmd, "trajectory": traj})


def pipeline_has(pipeline, variable):
    """Whether the pipeline file declares `variable` (so --set is accepted)."""
    with open(pipeline) as f:
        in_vars = False
        for line in f:
            if line.startswith("variables:"):
                in_vars = True
                continue
            if in_vars:
                if line and not line[0].isspace() and not line.startswith("#"):
                    break
                if line.strip().split(":")[0] == variable:
                    return True
    return False


def compare(cfg):
    shutil.rmtree("references", ignore_errors=True)
    os.makedirs("references")
    for d in cfg["datasets"]:
        ref = reference_path(cfg, d["name"])
        ext = ".csv" if ref.endswith(".csv") else ".txt"
        os.symlink(os.path.abspath(ref), os.path.join("references", d["name"] + ext))
    cmd = [cfg["inspectmap"], "compare", "--ref-dir", "references", "--runs", str(cfg["repeats"]),
           "--metric", cfg["compare"]["metric"], "--align", cfg["compare"]["align"],
           "--max-diff", str(cfg["compare"]["max_diff_s"]), "--out", "compare"]
    for s in cfg["systems"]:
        name = s["name"] + (":" + s["align"] if s["align"] else "")
        pattern = os.path.abspath(os.path.join("runs", "{seq}", s["name"], "run{run}", s["trajectory"]))
        cmd += ["--system", name + "=" + pattern]
    for b in cfg["baselines"]:
        cmd += ["--system", b["name"] + (":" + b["align"] if b["align"] else "") + "=" + b["pattern"]]
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def statuses(cfg):
    out = []
    for s in cfg["systems"]:
        for d in s["datasets"]:
            for k in range(1, cfg["repeats"] + 1):
                p = os.path.join("runs", d, s["name"], "run%d.status.json" % k)
                if os.path.isfile(p):
                    out.append(load(p))
    return out


def plots(cfg, rows, systems):
    """A grouped bar chart of the table (one group per sequence); None without matplotlib."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    seqs = sorted({r["sequence"] for r in rows})
    fig, ax = plt.subplots(figsize=(10, 4.5))
    width = 0.8 / max(1, len(systems))
    for i, s in enumerate(systems):
        vals = []
        for q in seqs:
            v = [r for r in rows if r["sequence"] == q and r["system"] == s and r["median"]]
            vals.append(float(v[0]["median"]) if v else float("nan"))
        ax.bar([j + i * width for j in range(len(seqs))], vals, width, label=s)
    ax.set_xticks([j + 0.4 - width / 2 for j in range(len(seqs))])
    ax.set_xticklabels(seqs, rotation=20, ha="right")
    ax.set_ylabel(cfg["compare"]["metric"] + " [m]")
    ax.set_yscale("log")
    ax.legend(fontsize=8, ncol=min(4, len(systems)))
    fig.tight_layout()
    os.makedirs("report", exist_ok=True)
    fig.savefig("report/table.png", dpi=110)
    return "table.png"


def table(cfg, rows, precision=4):
    """The papers' layout: sequences as rows, systems as columns, best in bold; a cell is
    the median over the repeats with the spread, "failed" when runs failed, "n/a" where
    the system was not scheduled on that data set."""
    scheduled = {s["name"]: set(s["datasets"]) for s in cfg["systems"]}
    systems = [s["name"] for s in cfg["systems"]] + [b["name"] for b in cfg["baselines"]]
    seqs = sorted({r["sequence"] for r in rows})
    cell = {(r["sequence"], r["system"]): r for r in rows}
    out = "<table><tr><th>sequence</th>" + "".join("<th>%s</th>" % html.escape(x) for x in systems) + "</tr>"
    for q in seqs:
        out += "<tr><td>%s</td>" % html.escape(q)
        for x in systems:
            r = cell.get((q, x))
            if x in scheduled and q not in scheduled[x]:
                out += '<td class="na">n/a</td>'
            elif r is None or not r["median"]:
                what = "failed" if r is not None and r["status"] == "failed" else ("missing" if x in scheduled else "&ndash;")
                out += '<td class="fail">%s</td>' % what if x in scheduled else "<td>%s</td>" % what
            else:
                v = "%.*f" % (precision, float(r["median"]))
                if int(r["runs"]) > 1:
                    v += ' <span class="spread">(&Delta; %.*f)</span>' % (precision, float(r["spread"] or 0))
                if int(r["ok_runs"]) < int(r["runs"]):
                    v += " [%s/%s]" % (r["ok_runs"], r["runs"])
                out += "<td>%s</td>" % ("<b>%s</b>" % v if r["best"] == "1" else v)
        out += "</tr>\n"
    return out + "</table>"


def summary(cfg, rows, sts):
    """Per system, over the data sets it was scheduled on."""
    out = ("<table><tr><th>system</th><th>sequences with a value</th><th>runs ok</th>"
           "<th>best in rows</th><th>mean of medians [m]</th><th>seconds per run (mean)</th></tr>")
    for s in cfg["systems"]:
        mine = [r for r in rows if r["system"] == s["name"] and r["sequence"] in s["datasets"]]
        vals = [float(r["median"]) for r in mine if r["median"]]
        runs = [x for x in sts if x["system"] == s["name"]]
        out += "<tr><td>%s</td><td>%d/%d</td><td>%d/%d</td><td>%d</td><td>%s</td><td>%.1f</td></tr>" % (
            html.escape(s["name"]), len(vals), len(s["datasets"]), sum(x["ok"] for x in runs),
            len(s["datasets"]) * cfg["repeats"], sum(r["best"] == "1" for r in mine),
            "%.4f" % (sum(vals) / len(vals)) if vals else "n/a",
            sum(x["seconds"] for x in runs) / len(runs) if runs else 0)
    for b in cfg["baselines"]:
        mine = [r for r in rows if r["system"] == b["name"] and r["median"]]
        out += "<tr><td>%s (baseline)</td><td>%d</td><td></td><td>%d</td><td>%s</td><td></td></tr>" % (
            html.escape(b["name"]), len(mine), sum(r["best"] == "1" for r in mine),
            "%.4f" % (sum(float(r["median"]) for r in mine) / len(mine)) if mine else "n/a")
    return out + "</table>"


def report(cfg):
    with open("compare/table.csv") as f:
        rows = list(csv.DictReader(f))
    systems = [s["name"] for s in cfg["systems"]] + [b["name"] for b in cfg["baselines"]]
    sts = statuses(cfg)
    sims = [load(os.path.join("data", d["name"] + ".status.json")) for d in cfg["datasets"]
            if d["simulate"] and os.path.isfile(os.path.join("data", d["name"] + ".status.json"))]
    total = sum(s["seconds"] for s in sts)
    sim_total = sum(s["seconds"] for s in sims)
    span = (max(s["end"] for s in sts) - min(s["start"] for s in sts)) if sts else 0.0
    png = plots(cfg, rows, systems)
    warnings = ""
    if os.path.isfile("compare/table.md"):
        with open("compare/table.md") as f:
            md = f.read()
        if "## Warnings" in md:
            items = [l[2:] for l in md.split("## Warnings", 1)[1].splitlines() if l.startswith("- ")]
            warnings = "<h2>Warnings</h2><ul>" + "".join("<li>%s</li>" % html.escape(w) for w in items) + "</ul>"
    runs = "".join(
        "<tr><td>%s</td><td>%s</td><td>%d</td><td class=\"%s\">%s</td><td>%.1f</td></tr>" % (
            html.escape(s["dataset"]), html.escape(s["system"]), s["repeat"],
            "ok" if s["ok"] else "fail", "ok" if s["ok"] else "failed (exit %d)" % s["exit"], s["seconds"])
        for s in sorted(sts, key=lambda s: (s["dataset"], s["system"], s["repeat"])))
    page = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Batch %(name)s</title>
<style>
body{font-family:sans-serif;margin:2em;max-width:70em}
table{border-collapse:collapse;margin:1em 0}
td,th{border:1px solid #bbb;padding:.3em .6em;text-align:right}
td:first-child,th:first-child{text-align:left}
.fail{color:#b00}.ok{color:#070}.na{color:#999}.spread{color:#666;font-size:85%%}
img{max-width:100%%}
</style></head><body>
<h1>Batch %(name)s</h1>
<p>%(jobs)d runs (%(repeats)d repeat%(s)s), %(ok)d ok, %(failed)d failed; run time summed %(total).1f s
(and %(sim).1f s simulating %(nsim)d data sets), from the first run's start to the last one's end
%(span).1f s. Batch file: <code>%(file)s</code>.</p>
<h2>%(metric)s [m]</h2>
<p>Median over the repeats (&Delta; = max - min), best per row in bold; n/a: not scheduled; [k/N]: k of N runs gave a value.</p>
%(table)s
%(plot)s
<h2>Per system</h2>
%(summary)s
%(warnings)s
<h2>Runs</h2>
<table><tr><th>data set</th><th>system</th><th>repeat</th><th>status</th><th>seconds</th></tr>
%(runs)s</table>
<p>The tables in Markdown, CSV, LaTeX and HTML: <code>compare/</code>. Each run's folder:
<code>runs/DATASET/SYSTEM/runK/</code> (its own report in report/).</p>
</body></html>
""" % {"name": html.escape(cfg["name"]), "jobs": len(sts), "repeats": cfg["repeats"],
       "s": "" if cfg["repeats"] == 1 else "s", "ok": sum(s["ok"] for s in sts),
       "failed": sum(not s["ok"] for s in sts), "total": total, "span": span,
       "sim": sim_total, "nsim": len(sims),
       "file": html.escape(cfg["batch_file"]), "metric": html.escape(cfg["compare"]["metric"]),
       "table": table(cfg, rows),
       "plot": '<p><img src="%s" alt="the table as bars"></p>' % png if png else "<p>(no plot: matplotlib missing)</p>",
       "summary": summary(cfg, rows, sts), "warnings": warnings, "runs": runs}
    os.makedirs("report", exist_ok=True)
    with open("report/index.html.tmp", "w") as f:
        f.write(page)
    os.replace("report/index.html.tmp", "report/index.html")
    write_json("report/timing.json", {"runs": len(sts), "seconds_summed": total,
                                      "simulation_seconds_summed": sim_total, "span_s": span})


def main(argv):
    mode, cfg = argv[1], load(argv[2])
    if mode == "simulate":
        simulate(cfg, argv[3])
    elif mode == "run":
        run(cfg, argv[3], argv[4], argv[5])
    elif mode == "compare":
        compare(cfg)
    elif mode == "report":
        report(cfg)
    else:
        sys.exit("job.py: unknown mode " + mode)


if __name__ == "__main__":
    main(sys.argv)
