"""An HTN planner with SHOP2 semantics (SHOP3 where they differ), in pure Python.

It reads SHOP domains and problems as they are written (``defdomain``, ``defproblem``,
``make-problem``), searches as SHOP2 does (depth-first forward decomposition, first / all / shortest /
cheapest plans, limits on time, nodes and depth), returns plans with their decomposition trees, and
explains failures.  See ``python -m planner shop --help`` for the command line.
"""

from .errors import (
    LispEvaluationError,
    ShopError,
    ShopSyntaxError,
    UnboundVariableError,
    UnknownTaskError,
    UnsupportedFunctionError,
)
from .loader import parse_domain, parse_domains, parse_problems
from .model import Axiom, Branch, Domain, Method, Operator, Problem, TaskAtom, TaskList
from .plan import Plan, PlanTree, SearchResult, Stats, Step, TreeNode
from .planfile import parse_plan
from .search import Planner, find_plans, prepare
from .validate import Validation, validate_plan
from .writer import write_domain, write_problem

__all__ = [
    "parse_domain",
    "parse_domains",
    "parse_problems",
    "find_plans",
    "prepare",
    "write_domain",
    "write_problem",
    "parse_plan",
    "Domain",
    "Problem",
    "Plan",
    "Step",
    "SearchResult",
    "ShopError",
    "ShopSyntaxError",
    "UnknownTaskError",
    "UnboundVariableError",
    "UnsupportedFunctionError",
    "LispEvaluationError",
    "Operator",
    "Method",
    "Axiom",
    "Branch",
    "TaskAtom",
    "TaskList",
    "PlanTree",
    "TreeNode",
    "Stats",
    "Planner",
    "validate_plan",
    "Validation",
]
