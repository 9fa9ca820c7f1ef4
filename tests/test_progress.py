"""-pic_progress (src/progress.c): one line on standard error, rewritten in place with a carriage
return at most a few times a second, with the step, the time, the percentage of the final time and
the wall time left, ended with a newline at the end of the run; only rank 0 prints; on by default
when standard error is a terminal, off otherwise; the results are the same with it as without.
"""
import os
import re
import subprocess

import numpy as np
import pytest

from conftest import MPI_ENV, command, parse_summary, run, run_and_load

SOD = ["-pic_scene", "sod", "-pic_da_grid_x", 100, "-pic_ppc", 20]
LINE = re.compile(r"^progress: step (\d+) t (\S+) (\d+\.\d)% left (\d+:\d\d:\d\d|\?) *$")


def run_raw(args, cwd, ranks=1):
    """Runs picgas (it must succeed) with its standard error read as bytes, so that the carriage
    returns stay (conftest.run() reads text, which turns them into newlines): (summary, stderr)."""
    env = dict(os.environ)
    env.update(MPI_ENV)
    p = subprocess.run(command(args, ranks), cwd=str(cwd), env=env, stdin=subprocess.DEVNULL,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
    out, err = p.stdout.decode(), p.stderr.decode()
    assert p.returncode == 0, "picgas failed (%d):\n%s\n%s" % (p.returncode, out, err)
    return parse_summary(out), err


def progress_lines(stderr):
    """The lines of a progress output: the texts between carriage returns, parsed as (step, t,
    percent, left), after checking that it is one line ended by one newline."""
    assert stderr.startswith("\r") and stderr.endswith("\n") and stderr.count("\n") == 1, repr(stderr)
    out = []
    for text in stderr[1:-1].split("\r"):
        m = LINE.match(text)
        assert m, "progress line %r does not match %s" % (text, LINE.pattern)
        out.append((int(m.group(1)), float(m.group(2)), float(m.group(3)), m.group(4)))
    return out


def test_progress_line(tmp_path):
    """From step 0 to the last step at the final time, 100 % and no time left, then a newline;
    steps and times increase."""
    summary, err = run_raw(SOD + ["-pic_progress", 1], tmp_path)
    lines = progress_lines(err)
    assert lines[0] == (0, 0.0, 0.0, "?")
    assert lines[-1] == (summary["steps"], 0.2, 100.0, "0:00:00"), lines[-1]
    for a, b in zip(lines, lines[1:]):
        assert b[0] > a[0] and b[1] > a[1] and b[2] >= a[2], (a, b)
    # at most four a second, and the first and the last
    assert len(lines) <= 2 + 4 * summary["wall"] + 1, (len(lines), summary["wall"])


@pytest.mark.slow
def test_progress_updates_and_estimate(tmp_path):
    """A run of about a second: lines in between, each a quarter of a second or more apart, with
    an estimate of the time left."""
    summary, err = run_raw(["-pic_scene", "sod", "-pic_da_grid_x", 1600, "-pic_progress"], tmp_path)
    lines = progress_lines(err)
    wall = summary["wall"]
    assert len(lines) <= 2 + 4 * wall + 1, (len(lines), wall)
    if wall > 0.6:
        middle = lines[1:-1]
        assert middle, lines
        for step, t, pct, left in middle:
            # the percentage is cut to a tenth (100.0 % only at the end); t is printed to 6 digits
            assert 0 <= pct < 100 and -0.01 <= 100 * t / 0.2 - pct <= 0.11 and left != "?", (step, t, pct)
            h, m, s = map(int, left.split(":"))
            assert 0 <= 3600 * h + 60 * m + s <= 10 * wall + 1, left


def test_progress_off(tmp_path):
    """-pic_progress 0, and by default with standard error a pipe: nothing on standard error."""
    for extra in (["-pic_progress", 0], []):
        res = run(SOD + extra, cwd=tmp_path)
        assert res.stderr == "", (extra, res.stderr)


@pytest.mark.slow
def test_progress_on_a_terminal_by_default(tmp_path):
    """Standard error a terminal (a pseudo-terminal here): the line is there without the option,
    and -pic_progress 0 switches it off."""
    def on_pty(args):
        master, slave = os.openpty()
        env = dict(os.environ)
        env.update(MPI_ENV)
        p = subprocess.Popen(command(args), cwd=str(tmp_path), env=env, stdin=subprocess.DEVNULL,
                             stdout=subprocess.PIPE, stderr=slave)
        os.close(slave)
        data = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # EIO: every writer closed the terminal
                break
            if not chunk:
                break
            data += chunk
        os.close(master)
        out, _ = p.communicate(timeout=120)
        assert p.returncode == 0, (out, data)
        return data.decode().replace("\r\n", "\n")  # the terminal's output processing: \n -> \r\n

    lines = progress_lines(on_pty(SOD))
    assert lines[-1][2] == 100.0 and lines[-1][3] == "0:00:00"
    assert on_pty(SOD + ["-pic_progress", 0]) == ""


@pytest.mark.slow
def test_progress_changes_no_result(tmp_path):
    """The outputs with and without the line: every dataset bit for bit, the same summary (but
    for the wall time and what follows from it)."""
    (tmp_path / "on").mkdir()
    (tmp_path / "off").mkdir()
    s1, o1 = run_and_load(SOD + ["-pic_progress", 1], tmp_path / "on")
    s0, o0 = run_and_load(SOD + ["-pic_progress", 0], tmp_path / "off")
    for group in ("grid", "particles"):
        a, b = getattr(o1, group), getattr(o0, group)
        assert set(a) == set(b)
        for k in a:
            assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k]), "/%s/%s differs" % (group, k)
    volatile = {"wall", "particle_steps_per_s", "peak_rss_mb"}
    assert {k: v for k, v in s1.items() if k not in volatile} == {k: v for k, v in s0.items() if k not in volatile}


def test_progress_at_the_step_limit(tmp_path):
    """A run stopped by -pic_ts_max_steps ends its line there."""
    _, err = run_raw(SOD + ["-pic_progress", "-pic_ts_max_steps", 7], tmp_path)
    lines = progress_lines(err)
    assert lines[-1][0] == 7 and lines[-1][3] == "0:00:00" and lines[-1][2] < 100


@pytest.mark.slow
def test_progress_rank_0_only(tmp_path):
    summary, err = run_raw(SOD + ["-pic_progress", 1], tmp_path, ranks=2)
    lines = progress_lines(err)
    assert lines[-1][0] == summary["steps"]


def test_progress_bad_value(tmp_path):
    res = run(SOD + ["-pic_progress", "maybe"], cwd=tmp_path, check=False)
    assert res.returncode != 0
    assert "-pic_progress maybe: give 1 or 0" in res.stderr, res.stderr
