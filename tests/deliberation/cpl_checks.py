"""Checks of generated CPL text with SBCL: that the Lisp reader accepts it (balanced, every comma
inside a backquote) and that, run against stand-ins for CRAM's macros (with-designators is LET*),
every designator is bound before it is used.  The stand-in ``with-designators`` prints each designator's
value (``DESIGNATOR NAME value``), so tests can compare what CRAM would receive."""

from __future__ import annotations

import re
import subprocess
import tempfile
from pathlib import Path

from tests.tools import required_tool

STANDINS = """
(defmacro def-cram-function (name args &body body) `(defun ,name ,args ,@body))
(defmacro with-designators (bindings &body body)
  `(let* ,bindings
     ,@(mapcar (lambda (b) `(let ((*print-pretty* nil)) (format t "DESIGNATOR ~A ~S~%" ',(first b) ,(first b))))
               bindings)
     ,@body))
(defun object (description) (list :object description))
(defun location (description) (list :location description))
(defvar *steps* nil)
(defun achieve-operator (form) (push form *steps*))
;; CRAM's failure handling (cram_language/src/tasks/failures.lisp), without its logging hooks and
;; error envelopes: RETRY re-runs the body, DO-RETRY counts down a counter of WITH-RETRY-COUNTERS
(define-condition plan-failure (serious-condition) ())
(defmacro with-failure-handling (clauses &body body)
  (let ((tag (gensym "WFH")))
    `(block nil
       (tagbody ,tag
          (flet ((retry () (go ,tag)))
            (declare (ignorable (function retry)))
            (handler-bind ,(mapcar (lambda (c) `(,(first c) (lambda ,(second c) ,@(cddr c)))) clauses)
              (return (progn ,@body))))))))
(defmacro with-retry-counters (definitions &body body)
  (let ((counters (mapcar (lambda (d) (cons (first d) (gensym (symbol-name (first d))))) definitions)))
    `(let ,(mapcar (lambda (c) (list (cdr c) (second (assoc (car c) definitions)))) counters)
       (macrolet ((do-retry (counter &body forms)
                    (let ((name (cdr (assoc counter ',counters))))
                      `(when (> ,name 0) (decf ,name) ,@forms))))
         ,@body))))
"""


def _sbcl(*evals: str) -> subprocess.CompletedProcess:
    args = [required_tool("sbcl"), "--noinform", "--non-interactive", "--no-sysinit", "--no-userinit"]
    for e in evals:
        args += ["--eval", e]
    return subprocess.run(args, capture_output=True, text=True, timeout=60)


def sbcl_read_forms(text: str) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "plan.lisp"
        path.write_text(text)
        return _sbcl(
            f'(with-open-file (s "{path}") (loop for f = (read s nil) while f count f))', "(sb-ext:exit :code 0)"
        )


def sbcl_run_plan(text: str, function: str = "generated-plan") -> subprocess.CompletedProcess:
    """Loads the plan with the stand-ins, calls it, prints each achieved operator form (one a line).
    An unbound designator makes SBCL signal UNBOUND-VARIABLE, so the exit code is not 0."""
    with tempfile.TemporaryDirectory() as d:
        standins, plan = Path(d) / "standins.lisp", Path(d) / "plan.lisp"
        standins.write_text(STANDINS)
        plan.write_text(text)
        return _sbcl(
            f'(load "{standins}")',
            '(handler-bind ((warning (lambda (w) (format t "WARNING: ~A~%" w) (sb-ext:exit :code 3))))'
            f' (load "{plan}"))',
            f"({function})",
            '(let ((*print-pretty* nil)) (dolist (s (reverse *steps*)) (format t "STEP ~S~%" s)))',
            "(sb-ext:exit :code 0)",
        )


def designator_values(run: subprocess.CompletedProcess) -> dict[str, str]:
    """``{"START-REGION": "(:LOCATION (...))", ...}`` from the output of :func:`sbcl_run_plan`."""
    out = {}
    for line in run.stdout.splitlines():
        if line.startswith("DESIGNATOR "):
            _, name, value = line.split(" ", 2)
            out[name] = value
    return out


def defined_before_use(text: str) -> list[str]:
    """A textual check independent of SBCL: every ``,name`` in a designator refers to a designator
    defined above it; every ``,name`` in a step refers to some designator. Returns the violations."""
    problems, defined = [], []
    body = text.split("(achieve-operator", 1)
    for m in re.finditer(r"^\s+\(+([a-z0-9-]+)\n\s+\((object|location) (.*)$", body[0], re.M):
        name, _, form = m.groups()
        for ref in re.findall(r",([a-z0-9-]+)", form):
            if ref not in defined:
                problems.append(f"{name} uses {ref} before it is defined")
        defined.append(name)
    if len(body) > 1:
        for ref in re.findall(r",([a-z0-9-]+)", body[1]):
            if ref not in defined:
                problems.append(f"a step uses {ref}, which is not a designator")
    return problems
