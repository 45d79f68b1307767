"""Benchmark: SHOP3 itself on the IPC 2020 total-order HDDL problems, converted to SHOP2 syntax by the
project's own translator (planner.shop.hddl) and writer (planner.shop.writer).

The set is bench/planner.py's: per domain of a checkout of panda-planner-dev/ipc2020-domains
(``total-order/``), the five smallest problems by file size.  Each problem is translated, written as a
``defdomain`` and a ``defproblem`` file, loaded into SHOP3 (ASDF, from a checkout of
shop-planner/shop3 and its dependencies), and planned with
``(find-plans P :which :first :time-limit LIMIT :plan-tree t)`` (SHOP3's time limit is CPU time).
A problem counts as solved by SHOP3 when it returns a plan.  Each SHOP3 plan is mapped back (its steps
and SHOP3's plan tree, whose complex nodes carry the method label = the HDDL method name) to the IPC
2020 plan format and checked with the project's HDDL verifier (planner.shop.validate.verify_hddl_plan).
``--ours`` also runs the project's planner depth-first on the same problems with the same limit.

One SBCL process runs a domain's problems in turn; a problem that overruns ``3 * LIMIT + 20`` CPU
seconds of the SBCL process (a prover call that never reaches SHOP3's time check) or kills SBCL is counted as unsolved
and the process restarts with the next problem.

Exit status 2, with a message, when sbcl or SHOP3 (or one of its ASDF dependencies) is not there.

    .venv/bin/python bench/shop3_hddl.py --shop3 SHOP3_CHECKOUT --deps DEP_DIR [--deps ...] \\
        --hddl IPC2020_CHECKOUT [--limit 10] [--ours] [--markdown] [--only DOMAIN,...]

``--deps`` are directories searched recursively for ``.asd`` files (alexandria, iterate,
trivial-garbage, random-state, documentation-utils, trivial-indent, pddl-tools, fiveam-asdf);
Debian's ``/usr/share/common-lisp/source`` (cl-alexandria, cl-iterate) is always searched.
"""

from __future__ import annotations

import argparse
import os
import select
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

_CHILDREN: set[subprocess.Popen[bytes]] = set()  # SBCL processes running now, ended if we are stopped
DEBIAN_LISP = Path("/usr/share/common-lisp/source")
MISSING = 2
GOAL_ACTION = "__goal"  # planner.shop.hddl.GOAL without its "!"


def _lisp_string(s: str | Path) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


def registry_forms(shop3: Path, deps: list[Path]) -> str:
    trees = [shop3, *deps] + ([DEBIAN_LISP] if DEBIAN_LISP.is_dir() else [])
    entries = " ".join(f"(:tree {_lisp_string(t)})" for t in trees)
    return (
        "(require :asdf)\n"
        f"(asdf:initialize-source-registry '(:source-registry {entries} :ignore-inherited-configuration))\n"
    )


LOADER = """
(handler-case (asdf:load-system :shop3)
  (serious-condition (e)
    (format t "~&@@LOADFAIL ~a~%" (remove #\\Newline (princ-to-string e)))
    (finish-output)
    (sb-ext:exit :code 3 :abort t)))
(format t "~&@@SHOP3 ~a~%" (asdf:component-version (asdf:find-system :shop3)))
(finish-output)
"""

RUNNER = """
(defun bench-ipc (name plan)
  ;; the classic plan tree of find-plans keeps nodes of undone reductions; SHOP3's own HDDL output
  ;; needs find-plans-stack's tree: plan again with it and print SHOP3's IPC plan if the plan is the same
  (handler-case
      (multiple-value-bind (plans trees)
          (let ((*standard-output* (make-broadcast-stream)))
            (shop:find-plans-stack (intern (string-upcase name) :shop-user) :which :first :plan-tree t :verbose 0))
        (when plans
          (let ((*print-case* :downcase) (*print-pretty* nil))
            (format t "~&@@SAME ~d~%" (if (equal (shop:shorter-plan (first plans)) plan) 1 0))
            (format t "~&@@IPC ~a~%"
                    (substitute #\\| #\\Newline
                                (with-output-to-string (s)
                                  (hddl-translator:print-hddl-plan
                                   (hddl-translator:hddl-plan (first plans) (first trees)) s)))))))
    (serious-condition (e)
      (format t "~&@@IPCERROR ~a~%" (substitute #\\Space #\\Newline (princ-to-string e))))))

(defun bench-run (index dom prob name limit)
  (format t "~&@@BEGIN ~d~%" index)
  (finish-output)
  (handler-case
      (let ((*package* (find-package :shop-user)))
        (let ((*standard-output* (make-broadcast-stream)))
          (load dom)
          (load prob))
        (let ((c0 (get-internal-run-time)))
          (multiple-value-bind (plans run trees)
              (let ((*standard-output* (make-broadcast-stream)))
                (shop:find-plans (intern (string-upcase name) :shop-user)
                                 :which :first :time-limit limit :verbose 0 :plan-tree t))
            (declare (ignore run))
            (let ((*print-case* :downcase) (*print-pretty* nil) (*print-right-margin* most-positive-fixnum))
              (format t "~&@@CPU ~,4f~%" (/ (- (get-internal-run-time) c0) internal-time-units-per-second))
              (when plans
                (format t "~&@@PLAN ~s~%" (shop:shorter-plan (first plans)))
                (format t "~&@@TREE ~s~%" (first trees))
                (finish-output)
                (bench-ipc name (shop:shorter-plan (first plans))))))))
    (serious-condition (e)
      (format t "~&@@ERROR ~a~%" (substitute #\\Space #\\Newline (princ-to-string e)))))
  (format t "~&@@END ~d~%" index)
  (finish-output))
"""


@dataclass
class Outcome:
    status: str  # solved, unsolved (no plan within the limit), error, timeout, crashed, refused
    cpu: float | None = None
    plan: Any = None
    tree: Any = None
    detail: str = ""
    ipc: str | None = None  # SHOP3's own IPC 2020 plan (hddl-plan of find-plans-stack), same plan only


def _ipc_text(line: str) -> str:
    """SHOP3's print-hddl-plan output (newlines sent as ``|``) in the plain IPC format: no
    parentheses, and without the ``__goal`` action the translation adds for the problem's goal."""
    rows = [r.replace("(", " ").replace(")", " ").split() for r in line.split("|")]
    goal = {r[0] for r in rows if len(r) == 2 and r[1] == GOAL_ACTION}
    out = []
    for r in rows:
        if not r or (len(r) == 2 and r[1] == GOAL_ACTION):
            continue
        if r[0] == "root":
            r = [w for w in r if w not in goal]
        elif "->" in r:
            k = r.index("->")
            r = r[: k + 2] + [w for w in r[k + 2 :] if w not in goal]
        out.append(" ".join(r))
    return "\n".join(out) + "\n"


HEAP_MB = 2048  # SBCL's --dynamic-space-size; --heap sets it


def sbcl_command(sbcl: str, script: Path) -> list[str]:
    return [sbcl, "--dynamic-space-size", str(HEAP_MB), "--noinform", "--non-interactive", "--load", str(script)]


def check_shop3(sbcl: str, shop3: Path, deps: list[Path], work: Path) -> str:
    """SHOP3's version, loading (and compiling, the first time) it; exits 2 when that fails."""
    script = work / "load.lisp"
    script.write_text(registry_forms(shop3, deps) + LOADER)
    env = dict(os.environ, XDG_CACHE_HOME=str(work.parent / "cache"))
    try:
        out = subprocess.run(sbcl_command(sbcl, script), capture_output=True, text=True, timeout=900, env=env)
    except subprocess.TimeoutExpired:
        print("SHOP3 did not load within 900 s", file=sys.stderr)
        raise SystemExit(MISSING) from None
    for line in out.stdout.splitlines():
        if line.startswith("@@SHOP3 "):
            return line.split(" ", 1)[1]
    fail = [ln for ln in (out.stdout + out.stderr).splitlines() if "@@LOADFAIL" in ln or "rror" in ln]
    print("SHOP3 could not be loaded with ASDF:", file=sys.stderr)
    print("  " + "\n  ".join(fail[-5:] or (out.stdout + out.stderr).splitlines()[-10:]), file=sys.stderr)
    raise SystemExit(MISSING)


def _cpu_of(pid: int) -> float:
    """CPU seconds (user + system) the running process ``pid`` has used so far (Linux /proc)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_domain(
    sbcl: str, shop3: Path, deps: list[Path], work: Path, jobs: list[tuple[int, Path, Path, str]], limit: float
) -> dict[int, Outcome]:
    """Run ``jobs`` (index, domain file, problem file, problem name) in SBCL processes."""
    from planner.shop.errors import ShopError
    from planner.shop.sexpr import read_one

    results: dict[int, Outcome] = {}
    pending = list(jobs)
    env = dict(os.environ, XDG_CACHE_HOME=str(work.parent / "cache"))
    while pending:
        script = work / "run.lisp"
        calls = "\n".join(
            f"(bench-run {i} {_lisp_string(d)} {_lisp_string(p)} {_lisp_string(n)} {limit:g})" for i, d, p, n in pending
        )
        script.write_text(registry_forms(shop3, deps) + LOADER + RUNNER + calls + "\n")
        errfile = work / "sbcl.err"
        with errfile.open("wb") as err:
            proc = subprocess.Popen(sbcl_command(sbcl, script), stdout=subprocess.PIPE, stderr=err, env=env, text=False)
        _CHILDREN.add(proc)
        assert proc.stdout is not None
        current: int | None = None
        deadline = 300.0  # CPU seconds of the SBCL process: loading SHOP3
        wall_deadline = time.monotonic() + 3600.0
        buf = b""
        cur: dict[str, Any] = {}
        killed = False
        while True:
            if _cpu_of(proc.pid) > deadline or time.monotonic() > wall_deadline:
                proc.kill()
                killed = True
                break
            ready, _, _ = select.select([proc.stdout], [], [], 1.0)
            if not ready:
                continue
            chunk = os.read(proc.stdout.fileno(), 1 << 16)
            if not chunk:
                break
            buf += chunk
            *lines, buf = buf.split(b"\n")
            for raw in lines:
                line = raw.decode("utf-8", "replace")
                if line.startswith("@@BEGIN "):
                    current = int(line.split()[1])
                    cur = {}
                    deadline = _cpu_of(proc.pid) + 3 * limit + 20
                    wall_deadline = time.monotonic() + 30 * (3 * limit + 20)  # a loaded machine
                elif line.startswith("@@CPU "):
                    cur["cpu"] = float(line.split()[1])
                elif line.startswith("@@PLAN "):
                    cur["plan"] = line[7:]
                elif line.startswith("@@TREE "):
                    cur["tree"] = line[7:]
                elif line.startswith("@@SAME "):
                    cur["same"] = line[7:].strip() == "1"
                elif line.startswith("@@IPC "):
                    cur["ipc"] = _ipc_text(line[6:])
                elif line.startswith("@@IPCERROR "):
                    cur["ipcerror"] = line[11:][:200]
                elif line.startswith("@@ERROR "):
                    cur["error"] = line[8:]
                elif line.startswith("@@END ") and current is not None:
                    if "error" in cur:
                        results[current] = Outcome("error", cur.get("cpu"), detail=cur["error"][:300])
                    elif "plan" in cur:
                        try:
                            results[current] = Outcome(
                                "solved", cur.get("cpu"), read_one(cur["plan"]), read_one(cur.get("tree", "()"))
                            )
                            results[current].ipc = cur.get("ipc") if cur.get("same") else None
                            results[current].detail = cur.get("ipcerror", "") or (
                                "" if cur.get("same", True) else "find-plans-stack found another plan"
                            )
                        except ShopError as exc:  # a plan SHOP3 printed that the reader refuses
                            results[current] = Outcome("solved", cur.get("cpu"), detail=f"unreadable plan: {exc}")
                    else:
                        results[current] = Outcome("unsolved", cur.get("cpu"))
                    current = None
                    deadline = _cpu_of(proc.pid) + 60.0
                elif line.startswith("@@LOADFAIL"):
                    raise SystemExit(f"SHOP3 could not be loaded: {line}")
        proc.wait()
        _CHILDREN.discard(proc)
        done = {i for i, *_ in pending if i in results}
        if current is not None and current not in results:
            why = "wall-clock guard" if killed else "SBCL died"
            tail = errfile.read_bytes().decode("utf-8", "replace") + buf.decode("utf-8", "replace")
            if "Heap exhausted" in tail:
                why = f"heap exhausted ({HEAP_MB / 1024:g} GB dynamic space)"
            elif "Control stack exhausted" in tail:
                why = "control stack exhausted"
            results[current] = Outcome("timeout" if killed else "crashed", detail=why)
            done.add(current)
        elif not done and not killed:
            raise SystemExit("SBCL ended without running any problem")
        pending = [j for j in pending if j[0] not in results]
        if killed and current is None:
            for j in pending:
                results[j[0]] = Outcome("timeout")
            pending = []
    return results


def to_plan(shop_plan: Any, shop_tree: Any, translation: Any = None) -> Any:
    """The project's Plan (steps and decomposition tree) of SHOP3's plan and plan tree: a primitive
    node is ``(cost task position)``, a complex node ``(task reduction-label children)``.  SHOP3
    records no label for a reduction to an empty task list; the label is then the task's only HDDL
    method without subtasks (the first of them when there are several)."""
    from planner.shop.plan import Plan, PlanTree, Step, TreeNode

    empty: dict[str, list[str]] = {}
    if translation is not None:
        for m in translation.hddl_domain.methods:
            if not m.subtasks:
                empty.setdefault(str(m.task[0]), []).append(m.name)

    steps = tuple(Step(str(s[0]), tuple(s[1:])) for s in shop_plan)
    used: set[int] = set()

    def step_of(task: Any, position: Any) -> int:
        call = (str(task[0]), *task[1:])
        at = isinstance(position, int) and 0 <= position < len(steps) and position not in used
        if at and steps[position].call() == call:
            used.add(position)
            return position
        for i, s in enumerate(steps):
            if i not in used and s.call() == call:
                used.add(i)
                return i
        raise ValueError(f"plan tree step {call} is not in the plan")

    def node(n: Any) -> TreeNode:
        if isinstance(n[0], (int, float)) and len(n) == 3 and isinstance(n[1], tuple):
            return TreeNode(task=tuple(n[1]), step=step_of(n[1], n[2]))
        task, label, children = n[0], n[1], n[2] if len(n) > 2 else ()
        if children in ("nil", None):
            children = ()
        label = None if label in ("nil", ()) else str(label)
        if label is None and not children and empty.get(str(task[0])):
            label = empty[str(task[0])][0]
        return TreeNode(task=tuple(task), method=label, branch=label, children=tuple(node(c) for c in children))

    roots = tuple(node(r) for r in (shop_tree if shop_tree not in ("nil", None) else ()))
    return Plan(steps, float(len(steps)), PlanTree(roots))


def _bench_planner() -> Any:
    """bench/planner.py (its hddl_sets chooses the problems), loaded by path: its name is the package's."""
    import importlib.util

    if str(ROOT / "bench") not in sys.path:
        sys.path.append(str(ROOT / "bench"))  # for its ``machine`` import; after ROOT, so planner/ wins
    spec = importlib.util.spec_from_file_location("bench_planner", ROOT / "bench" / "planner.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def ours(t: Any, limit: float) -> tuple[bool, bool, float]:
    from planner.shop import find_plans
    from planner.shop.hddl import ipc_plan
    from planner.shop.validate import verify_hddl_plan

    c0 = time.process_time()
    result = find_plans(t.domain, t.problem, which="first", cpu_limit=limit, explain=False)
    spent = time.process_time() - c0
    if not result.plans:
        return False, False, spent
    return True, verify_hddl_plan(t, ipc_plan(result.plans[0])).ok, spent


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    finally:
        for proc in list(_CHILDREN):
            proc.kill()
            proc.wait()


def _main(argv: list[str] | None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--shop3", type=Path, required=True, help="a checkout of shop-planner/shop3 (holds shop3/shop3.asd)"
    )
    ap.add_argument("--deps", type=Path, action="append", default=[], help="a directory of SHOP3's ASDF dependencies")
    ap.add_argument("--hddl", type=Path, required=True, help="a checkout of panda-planner-dev/ipc2020-domains")
    ap.add_argument("--limit", type=float, default=10.0, help="CPU seconds per problem (default 10)")
    ap.add_argument("--sbcl", default="sbcl", help="the SBCL executable (default: sbcl on PATH)")
    ap.add_argument("--heap", type=int, default=2048, help="SBCL's heap (--dynamic-space-size) in MB (default 2048)")
    ap.add_argument("--only", default="", help="comma-separated domain folders to run (default: all)")
    ap.add_argument("--ours", action="store_true", help="also run the project's planner (depth-first) on each problem")
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--verbose", action="store_true", help="print every problem's outcome")
    args = ap.parse_args(argv)
    if args.heap < 256:
        print(f"--heap {args.heap}: at least 256 MB", file=sys.stderr)
        return MISSING
    global HEAP_MB
    HEAP_MB = args.heap

    sbcl = shutil.which(args.sbcl)
    if sbcl is None:
        print(f"sbcl not found ({args.sbcl!r}); install Debian's sbcl or pass --sbcl PATH", file=sys.stderr)
        return MISSING
    if not (args.shop3 / "shop3" / "shop3.asd").is_file() and not (args.shop3 / "shop3.asd").is_file():
        print(f"no SHOP3 checkout at {args.shop3} (shop3/shop3.asd is missing)", file=sys.stderr)
        return MISSING
    missing = [d for d in args.deps if not d.is_dir()]
    if missing:
        print(f"dependency directories not found: {', '.join(map(str, missing))}", file=sys.stderr)
        return MISSING
    if not args.hddl.is_dir():
        print(f"no IPC 2020 checkout at {args.hddl}", file=sys.stderr)
        return MISSING

    from planner.shop.errors import ShopError
    from planner.shop.hddl import ipc_plan, load
    from planner.shop.validate import verify_hddl_plan
    from planner.shop.writer import write_domain, write_problem

    hddl_sets = _bench_planner().hddl_sets

    with tempfile.TemporaryDirectory(prefix="shop3-hddl-") as tmp:
        work = Path(tmp) / "work"
        work.mkdir()
        try:
            version = check_shop3(sbcl, args.shop3.resolve(), [d.resolve() for d in args.deps], work)
        except SystemExit as exc:
            return int(exc.code) if isinstance(exc.code, int) else MISSING
        only = {s for s in args.only.split(",") if s}
        sets = [(n, ps) for n, ps in hddl_sets(args.hddl) if not only or n in only]
        print(
            f"SHOP3 {version} ({subprocess.run([sbcl, '--version'], capture_output=True, text=True).stdout.strip()}),"
            f" IPC 2020 total order ({args.hddl}), 5 smallest problems per domain,"
            f" (find-plans P :which :first :time-limit {args.limit:g} :plan-tree t):"
        )
        head = ["domain", "problems", "SHOP3 solved", "SHOP3 verified", "SHOP3 median cpu s"]
        if args.ours:
            head += ["ours solved", "ours verified"]
        if args.markdown:
            print("| " + " | ".join(head) + " |")
            print("|" + "---|" * len(head))
        totals = [0] * (len(head) - 1)
        notes: list[str] = []
        for name, pairs in sets:
            jobs = []
            translations = {}
            refused = 0
            ours_solved = ours_verified = 0
            for i, (dpath, ppath) in enumerate(pairs):
                try:
                    t = load(dpath.read_text(), ppath.read_text(), str(dpath), str(ppath))
                except ShopError as exc:
                    refused += 1
                    notes.append(f"{name}/{ppath.name}: refused by the translator: {exc}")
                    continue
                translations[i] = t
                dfile = work / f"{name}-{i}-domain.lisp"
                pfile = work / f"{name}-{i}-problem.lisp"
                dfile.write_text(write_domain(t.domain))
                pfile.write_text(write_problem(t.problem))
                jobs.append((i, dfile, pfile, str(t.problem.name)))
                if args.ours:
                    s, v, _ = ours(t, args.limit)
                    ours_solved += s
                    ours_verified += v
            results = run_domain(sbcl, args.shop3.resolve(), [d.resolve() for d in args.deps], work, jobs, args.limit)
            solved = verified = 0
            cpus = []
            for i, out in sorted(results.items()):
                ppath = pairs[i][1]
                if out.status == "solved":
                    solved += 1
                    if out.cpu is not None:
                        cpus.append(out.cpu)
                    if out.ipc is not None:
                        check = verify_hddl_plan(translations[i], out.ipc)
                        verified += check.ok
                        if not check.ok:
                            notes.append(f"{name}/{ppath.name}: SHOP3's plan fails the HDDL verifier: {check.error}")
                    elif out.plan is not None:
                        if out.detail:
                            notes.append(f"{name}/{ppath.name}: {out.detail}; mapping find-plans' tree instead")
                        try:
                            ok = verify_hddl_plan(
                                translations[i], ipc_plan(to_plan(out.plan, out.tree, translations[i]))
                            ).ok
                        except (ShopError, ValueError, IndexError, TypeError) as exc:
                            ok = False
                            notes.append(f"{name}/{ppath.name}: SHOP3 plan not mapped back: {exc}")
                        verified += ok
                        if not ok:
                            notes.append(f"{name}/{ppath.name}: SHOP3's plan fails the HDDL verifier")
                    else:
                        notes.append(f"{name}/{ppath.name}: {out.detail}")
                elif out.status in ("error", "timeout", "crashed"):
                    notes.append(f"{name}/{ppath.name}: SHOP3 {out.status} {out.detail}".rstrip())
                if args.verbose:
                    print(f"    {name}/{ppath.name}: {out.status} cpu={out.cpu}", flush=True)
            med = f"{statistics.median(cpus):.2f}" if cpus else "-"
            cells = [name, str(len(pairs)), str(solved), str(verified), med]
            nums = [len(pairs), solved, verified, 0]
            if args.ours:
                cells += [str(ours_solved), str(ours_verified)]
                nums += [ours_solved, ours_verified]
            totals = [a + b for a, b in zip(totals, nums, strict=True)]
            row = ("| " + " | ".join(cells) + " |") if args.markdown else "  " + " ".join(f"{c:>14s}" for c in cells)
            print(row, flush=True)
        summary = f"SHOP3 solved {totals[1]} of {totals[0]} ({totals[2]} verified)"
        if args.ours:
            summary += f"; ours solved {totals[4]} ({totals[5]} verified)"
        print(summary)
        for n in notes:
            print("  " + n)
    return 0


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # so that main's `finally` ends SBCL
    sys.exit(main())
