"""The command's exit (``hovertop.cli.exit_now``): it skips the interpreter's teardown, and
must lose nothing that the normal exit would keep: buffered output, the atexit handlers, a
thread still at work, the exit status. Each case runs in a fresh Python (the real exit)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _run(code: str, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )


def test_buffered_output_atexit_handlers_and_status_survive(tmp_path: Path) -> None:
    # 200 kB on a pipe is far beyond any stdio buffer: all of it must arrive, after the
    # handler that atexit would run, with the status given
    done = _run(
        """
        import atexit, sys
        from hovertop.cli import exit_now
        atexit.register(lambda: print("handler ran", file=sys.stderr))
        sys.stdout.write("x" * 200_000)
        sys.stderr.write("partial line, no newline")
        exit_now(3)
        """,
        tmp_path,
    )
    assert done.returncode == 3
    assert done.stdout == "x" * 200_000
    assert done.stderr == "partial line, no newlinehandler ran\n"


def test_a_running_thread_is_joined_first(tmp_path: Path) -> None:
    # a non-daemon thread still at work: the normal exit waits for it, so must this one
    marker = tmp_path / "thread_finished"
    done = _run(
        f"""
        import threading, time
        from pathlib import Path
        from hovertop.cli import exit_now
        def work():
            time.sleep(0.5)
            Path({str(marker)!r}).write_text("done")
        threading.Thread(target=work).start()
        exit_now(0)
        """,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert marker.read_text() == "done"


def test_forked_children_and_temporary_folders_are_cleaned_up(tmp_path: Path) -> None:
    # multiprocessing joins its children and weakref.finalize removes a TemporaryDirectory in
    # atexit handlers: both must still happen
    done = _run(
        """
        import multiprocessing, tempfile, time
        from hovertop.cli import exit_now
        folder = tempfile.TemporaryDirectory(dir=".")
        print(folder.name, flush=True)
        child = multiprocessing.get_context("fork").Process(target=time.sleep, args=(0.3,))
        child.start()
        exit_now(0)
        """,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / done.stdout.strip()).exists()
    assert list(tmp_path.iterdir()) == []


def test_the_command_line_through_a_pipe(tmp_path: Path) -> None:
    # the real entry point: the JSON of a command arrives whole, and a usage error keeps its
    # status (2) and message
    ok = subprocess.run(
        [
            sys.executable,
            "-m",
            "hovertop",
            "window",
            "--height",
            "0.55",
            "--top-radius",
            "0.25",
            "--json",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["height"] == 0.55
    bad = subprocess.run(
        [sys.executable, "-m", "hovertop", "window", "--height", "-1", "--top-radius", "0.25"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert bad.returncode == 2
    assert "--height" in bad.stderr


@pytest.mark.parametrize(
    "collected",
    [False, True],
    ids=["workers_still_at_work", "results_collected_workers_idle"],
)
def test_no_forked_worker_outlives_the_command(tmp_path: Path, collected: bool) -> None:
    # hovertop.forked's pool workers must be gone once the process has ended (an orphan would
    # wait for work for ever): each is reaped, or a zombie awaiting its reaper. Each worker
    # writes its pid first, then works 0.3 s; the command ends either while they work, or
    # after collecting their results, when they idle on the pool's queue (the case that
    # leaves orphans if the exit skips joining the pool's threads: checked by mutation)
    wait = "[job.result() for job in jobs]" if collected else "pass"
    done = _run(
        f"""
        import os, time
        from pathlib import Path
        from hovertop.cli import exit_now
        from hovertop.forked import Background
        def work(i):
            Path(f"worker{{i}}").write_text(str(os.getpid()))
            time.sleep(0.3)
        jobs = Background.together([(work, (0,)), (work, (1,))])
        {wait}
        exit_now(0)
        """,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    time.sleep(0.5)  # the workers' 0.3 s are over: nothing may be left running
    markers = sorted(tmp_path.glob("worker*"))
    assert len(markers) == 2  # both ran in workers (a 2-CPU machine; CI has two)
    for marker in markers:
        stat = Path(f"/proc/{int(marker.read_text())}/stat")
        if stat.exists():
            assert stat.read_text().rsplit(")", 1)[1].split()[0] == "Z", f"{marker.name} alive"
