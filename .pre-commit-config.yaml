# pre-commit install   (once; then every commit is linted like CI: ./dev lint)
# Local hooks run the tools pinned in requirements-dev.lock from .venv, so nothing is downloaded.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy (strict on planner/ and simulator/)
        entry: .venv/bin/mypy planner simulator
        language: system
        types: [python]
        pass_filenames: false
