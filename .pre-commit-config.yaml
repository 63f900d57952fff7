# Git hooks: `.venv/bin/pre-commit install`, then they run on each commit's staged files;
# `.venv/bin/pre-commit run --all-files` runs them over the whole tree.
# Every hook is local and runs the tool pinned in requirements/requirements.txt from .venv,
# so nothing is downloaded (make setup installs them). Settings live in pyproject.toml.
minimum_pre_commit_version: "4.0.0"
exclude: ^(bags/|build/|install/|log/)

repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check (with import sorting)
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true

      - id: codespell
        name: codespell
        entry: .venv/bin/codespell
        language: system
        types: [text]
        exclude: ^requirements/constraints\.txt$

      - id: mypy
        name: mypy (huhr_core, strict)
        # The files come from [tool.mypy] (all of huhr_core at once, so imports resolve);
        # the hook runs when any of them changes.
        entry: .venv/bin/mypy
        language: system
        files: ^src/huhr_core/huhr_core/.*\.py$
        pass_filenames: false
        require_serial: true
