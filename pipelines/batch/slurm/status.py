#!/usr/bin/python3
"""Snakemake cluster-status for Slurm: prints running, success or failed for a job id,
from `scontrol show job` (no accounting database needed)."""
import subprocess
import sys

RUNNING = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED", "RESIZING", "SIGNALING", "STAGE_OUT"}

job = sys.argv[1]
try:
    out = subprocess.run(["scontrol", "show", "job", "-o", job], capture_output=True, text=True, timeout=30).stdout
except Exception:
    print("running")  # the controller is busy: ask again later
    sys.exit(0)
state = ""
for field in out.split():
    if field.startswith("JobState="):
        state = field.split("=", 1)[1]
if state in RUNNING:
    print("running")
elif state == "COMPLETED":
    print("success")
elif state:
    print("failed")
else:
    # Forgotten by the controller (older than MinJobAge): ask sacct if there is one.
    try:
        acct = subprocess.run(["sacct", "-X", "-n", "-P", "-j", job, "-o", "State"], capture_output=True,
                              text=True, timeout=30).stdout.strip().split("\n")[0]
    except Exception:
        acct = ""
    print("success" if acct.startswith("COMPLETED") else "failed")
