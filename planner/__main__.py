"""``python -m planner``: the planner's command line.

* ``shop DOMAIN PROBLEM ...`` plans with the SHOP2-semantics HTN planner (:mod:`planner.shop.cli`);
* ``instantiate ...`` runs the deliberation pipeline (:mod:`planner.deliberation.cli`), imported only
  when asked for, so that ``shop`` works even where the deliberation layer is absent.
"""

from __future__ import annotations

import argparse
import os
import sys


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    from planner.shop import cli as shop_cli

    # usage errors exit 3 (bad input) in both commands, as their exit statuses promise; 2 is "a limit"
    parser = shop_cli.ArgumentParser(
        prog="python -m planner", description="HTN planning (SHOP2 semantics) and the deliberation layer"
    )
    sub = parser.add_subparsers(dest="command", metavar="{shop,instantiate}")
    sub.required = True
    shop = sub.add_parser(
        "shop",
        help="plan with a SHOP2 domain and problem file",
        description=shop_cli.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    shop_cli.add_arguments(shop)
    shop.set_defaults(run=shop_cli.run)
    instantiate = sub.add_parser("instantiate", help="turn an abstract task into a robot-specific plan")
    if argv and argv[0] == "instantiate":
        try:
            from planner.deliberation import cli as deliberation_cli
        except ImportError as exc:
            print(f"python -m planner instantiate is not available: {exc}", file=sys.stderr)
            return 3
        deliberation_cli.add_arguments(instantiate)
        instantiate.set_defaults(run=deliberation_cli.run)
    args = parser.parse_args(argv)
    try:
        status: int = args.run(args)
        return status
    except BrokenPipeError:
        # the reader went away (``... | head``): not an error of ours; keep Python from complaining at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
