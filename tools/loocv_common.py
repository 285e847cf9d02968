"""What tools/loocv_*.py share: where the shared data are, and running the production binary."""
import os
import subprocess
import sys

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def data_dir(dataset):
    """../shared/data/<dataset> (or JT_SHARED_DATA_DIR, /work/shared/data); None when absent."""
    for d in [os.environ.get("JT_SHARED_DATA_DIR", ""), "/work/shared/data",
              os.path.join(REPO, "..", "shared", "data")]:
        if d and os.path.isdir(os.path.join(d, dataset)):
            return os.path.join(d, dataset)
    return None


def run(cmd, tool):
    """Runs cmd and returns its stdout; exits naming `tool` and the command when it fails."""
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("%s: %s failed (exit %d): %s" % (tool, " ".join(cmd), r.returncode,
                                                 r.stderr.strip()))
    return r.stdout
