"""A sweep worker that dies (tests/sweep/test_sweep.py): for the cell named in $SAYTAP_TEST_VICTIM it
starts the real worker, kills it with SIGKILL once the cell's run folder holds answers (mid-run,
before its summary), then kills itself; any other cell runs as usual."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

sweep, name = sys.argv[1], sys.argv[2]
real = [sys.executable, "-m", "saytap_eval.sweep.cell", sweep, name]
if name != os.environ.get("SAYTAP_TEST_VICTIM"):
    os.execv(sys.executable, real)
proc = subprocess.Popen(real)
answers = Path(sweep) / "cells" / name / "responses.jsonl"
deadline = time.monotonic() + 120
while proc.poll() is None and not answers.exists() and time.monotonic() < deadline:
    time.sleep(0.02)
proc.kill()
proc.wait()
os.kill(os.getpid(), signal.SIGKILL)
