"""Fixtures of the project tests (the tiny project is described in :mod:`tiny_project`)."""

from __future__ import annotations

import pytest
from tiny_project import write_project


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """(project file, output folder, ProjectRun) of the tiny project, run once per session."""
    from wheelloader.project import run_project

    base = tmp_path_factory.mktemp("tiny")
    project = write_project(base)
    out = base / "out"
    return project, out, run_project(project, out)
