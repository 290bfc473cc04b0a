#!/usr/bin/env python3
"""Issue 22's cost bar in `make bench`: the demo bed (docs/examples/demo.ini) to t = 60 at the
default stepping against BDF2 at dt_max = 0.1 (time_tol = 0), both started together, one
thread each; prints their CPU seconds (of each child process, from wait4), the ratio (bar: at
least 3), the steps and the energy at t = 60 against the dt-converged reference E_c = 0.436707
(docs/validation.md "Session 7"; bar: within 2%). Usage: bench_time_control.py SKEIN REPO"""
import csv, os, re, shutil, subprocess, sys, tempfile

E_C = 0.436707

def ini(repo, path, over):
    text = open(os.path.join(repo, "docs/examples/demo.ini")).read()
    text = re.sub(r"(?m)^t_final = .*$", "t_final = 60", text)
    text = re.sub(r"(?m)^frames = .*$", "frames = false", text)
    text = re.sub(r"(?m)^checkpoint_interval = .*$", "checkpoint_interval = 1000", text)
    for k, v in over.items():
        if re.search(r"(?m)^%s = " % k, text):
            text = re.sub(r"(?m)^%s = .*$" % k, "%s = %s" % (k, v), text)
        else:
            text = text.replace("[run]\n", "[run]\n%s = %s\n" % (k, v), 1)
    open(path, "w").write(text)

def main():
    skein, repo = sys.argv[1], sys.argv[2]
    d = tempfile.mkdtemp(prefix="skein-bench-tc.")
    try:
        runs = {"default": {}, "bdf2_dtmax0.1": {"time_tol": "0", "dt_max": "0.1"}}
        procs = {}
        for name, over in runs.items():
            p = os.path.join(d, name + ".ini")
            ini(repo, p, over)
            procs[name] = subprocess.Popen([skein, "run", p, "-o", os.path.join(d, name), "-t", "1", "--quiet"])
        cpu = {}
        while procs:
            pid, status, ru = os.wait4(-1, 0)
            for name, pr in list(procs.items()):
                if pr.pid == pid:
                    if status != 0:
                        print("bench_time_control: %s run failed (status %d)" % (name, status))
                        return 1
                    cpu[name] = ru.ru_utime + ru.ru_stime
                    del procs[name]
        print("demo to t = 60, one thread each, started together (CPU s):")
        for name in runs:
            last = list(csv.DictReader(open(os.path.join(d, name, "series.csv"))))[-1]
            print("  %-14s %7.2f CPU s, %4s steps, E(60) = %.6f (%+.2f%% of E_c = %g)" %
                  (name, cpu[name], last["step"], float(last["energy"]), 100 * (float(last["energy"]) / E_C - 1), E_C))
        print("  ratio bdf2_dtmax0.1 / default = %.2f (issue 22 bar: >= 3)" % (cpu["bdf2_dtmax0.1"] / cpu["default"]))
        return 0
    finally:
        shutil.rmtree(d, ignore_errors=True)

if __name__ == "__main__":
    sys.exit(main())
