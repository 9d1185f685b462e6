"""The steps of a multi-step job (`make demo`) and their outcome, for the report.

    python -m continuum.report.steps run DIR NAME -- COMMAND...   # run, log, record
    python -m continuum.report.steps check DIR                    # exit 1 if a step failed

``run`` runs COMMAND, copies its output to the terminal and to DIR/logs/NAME.log, records
{name, command, returncode, seconds, started, log, out} in DIR/steps.json (``out``: the
command's ``--out`` directory) and exits with the command's code. `superlub report DIR`
lists the steps, a failed one as FAILED with the end of its log; ``check`` names the failed
steps and exits 1 when there is one, so the job fails after its report is built.
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from continuum.results import atomic_write_text


def read(root):
    """The step records of DIR/steps.json ([] when there is none)."""
    f = Path(root) / "steps.json"
    return json.loads(f.read_text()) if f.exists() else []


def record(root, rec):
    """Add (or replace, by name) one step record in DIR/steps.json."""
    steps = [s for s in read(root) if s["name"] != rec["name"]] + [rec]
    atomic_write_text(Path(root) / "steps.json", json.dumps(steps, indent=1) + "\n")


def run(root, name, command):
    """Run ``command`` (a list), logging to DIR/logs/NAME.log; returns its exit code."""
    root = Path(root)
    log = root / "logs" / f"{name}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    t0, started = time.perf_counter(), time.time()
    with log.open("w") as fh:
        try:
            proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        except OSError as exc:
            fh.write(f"{exc}\n")
            code = 127
        else:
            for line in proc.stdout:
                sys.stdout.write(line)
                fh.write(line)
            code = proc.wait()
    out = command[command.index("--out") + 1] if "--out" in command[:-1] else None
    record(root, dict(name=name, command=" ".join(command), returncode=code,
                      seconds=round(time.perf_counter() - t0, 1), started=started,
                      log=log.relative_to(root).as_posix(), out=out))
    return code


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if len(argv) >= 5 and argv[0] == "run" and argv[3] == "--":
        return run(argv[1], argv[2], argv[4:])
    if len(argv) == 2 and argv[0] == "check":
        bad = [s for s in read(argv[1]) if s["returncode"] != 0]
        for s in bad:
            print(f"step {s['name']} FAILED (exit {s['returncode']}): {s['command']}; "
                  f"log {Path(argv[1]) / s['log']}", file=sys.stderr)
        return 1 if bad else 0
    print("usage: python -m continuum.report.steps run DIR NAME -- COMMAND... | check DIR",
          file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
