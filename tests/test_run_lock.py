"""gpstudy.run_lock: a stale Snakemake lock is removed only when no Snakemake process is alive in its directory.

The real crash (a toy run killed with SIGKILL, then `make smoke`) is
tests/test_workflow.py::test_a_killed_run_finishes_with_a_plain_rerun.
"""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gpstudy import run_lock


def _started(argv, cwd):
    """A child running ``argv`` in ``cwd``, returned once ``/proc`` shows its command line.

    Popen returns as soon as the exec begins; for a few microseconds after that the kernel shows an
    empty ``/proc/<pid>/cmdline``, which :func:`run_lock.live_snakemake` rightly does not count.
    """
    proc = subprocess.Popen(argv, cwd=cwd)
    deadline = time.monotonic() + 10
    while not Path(f"/proc/{proc.pid}/cmdline").read_bytes():
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"{argv} shows no command line after 10 s")
        time.sleep(0.001)
    return proc


def _locked(path):
    (path / run_lock.LOCKS).mkdir(parents=True)
    (path / run_lock.LOCKS / "0.input.lock").write_text("x\n")


@pytest.mark.parametrize("argv, expected", [
    (["/w/.venv/bin/python", "/w/.venv/bin/snakemake", "--cores", "2"], True),
    (["/usr/bin/snakemake"], True),
    (["python", "-m", "snakemake", "--unlock"], True),
    (["/w/.venv/bin/python", "/w/.snakemake/scripts/tmpab12.learn.py"], True),
    (["/bin/sh", "-c", "make smoke"], False),
    (["python", "-m", "pytest", "tests/test_snakemake.py"], False),
])
def test_snakemake_and_its_job_scripts_are_told_from_other_commands(argv, expected):
    assert run_lock._is_snakemake(argv) is expected


def test_no_lock_nothing_to_do(tmp_path):
    assert not run_lock.stale_lock(tmp_path)
    assert run_lock.unlock_if_stale(tmp_path, log=pytest.fail) is False


def test_a_lock_held_by_a_live_snakemake_process_is_left_alone(tmp_path):
    _locked(tmp_path)
    fake = tmp_path / "bin" / "snakemake"  # a process whose command is `snakemake`, living in tmp_path
    fake.parent.mkdir()
    fake.symlink_to("/bin/sleep")
    proc = _started([str(fake), "30"], cwd=tmp_path)
    try:
        assert run_lock.live_snakemake(tmp_path) == [proc.pid]
        assert not run_lock.stale_lock(tmp_path)
        said = []
        assert run_lock.unlock_if_stale(tmp_path, log=said.append) is False
        assert f"pid {proc.pid}" in said[0] and list((tmp_path / run_lock.LOCKS).iterdir())
    finally:
        proc.kill()
        proc.wait()
    assert run_lock.live_snakemake(tmp_path) == [] and run_lock.stale_lock(tmp_path)


def test_a_snakemake_process_elsewhere_does_not_count(tmp_path):
    _locked(tmp_path)
    other = tmp_path / "elsewhere"
    other.mkdir()
    fake = tmp_path / "snakemake"
    fake.symlink_to("/bin/sleep")
    proc = _started([str(fake), "30"], cwd=other)
    try:
        assert run_lock.live_snakemake(tmp_path) == [] and run_lock.stale_lock(tmp_path)
    finally:
        proc.kill()
        proc.wait()


def test_a_stale_lock_is_removed_by_snakemake_unlock(tmp_path):
    _locked(tmp_path)
    (tmp_path / "Snakefile").write_text("rule all:\n    output: 'x'\n    shell: 'touch {output}'\n")
    said = []
    assert run_lock.unlock_if_stale(tmp_path, log=said.append) is True
    locks = tmp_path / run_lock.LOCKS
    assert not (locks.exists() and list(locks.iterdir())) and "stale lock" in said[0]
    assert not run_lock.stale_lock(tmp_path)


def test_a_failing_unlock_says_why_and_exits_non_zero(tmp_path):
    _locked(tmp_path)  # no Snakefile: snakemake --unlock fails
    res = subprocess.run([sys.executable, "-m", "gpstudy.run_lock"], cwd=tmp_path, capture_output=True, text=True)
    assert res.returncode == 1 and "--unlock failed" in res.stderr
