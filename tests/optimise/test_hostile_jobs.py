"""Hostile optimisation jobs: job files, ``--workers``/``--scheduler``, checkpoints
(corrupt, truncated, foreign, wrong version, hostile), and worker lifetime (issue:
hardening).

Job and option cases are refused before anything is evaluated (exit 2, the field, the
value, the unit; no output folder left). A checkpoint that is not this job's journal is
refused on ``--resume`` (exit 2) without running anything in it and without touching
the folder. Killing a job with worker processes leaves no worker behind.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from railmj.core.tables import to_toml
from tests.hostile import Sandbox, cli, files_under, refused

ROOT = Path(__file__).resolve().parents[2]

JOB = {
    "job": {"name": "hostile", "method": "frequency", "objective": "rms"},
    "base": {
        "track": {"kind": "random", "seed": 1, "length": 600.0},
        "simulation": {"speed": 31.0, "duration": 15.0, "settle": 2.0},
    },
    "cma": {"popsize": 4, "sigma0": 0.25, "seed": 2, "max_evals": 8},
    "search": [
        {
            "layout": "Ly2",
            "parameters": {
                "lateral.c": {"min": 1.0e3, "max": 1.0e5, "unit": "N s/m"},
                "lateral.bp": {"min": 1.0, "max": 2.0e4, "unit": "kg"},
            },
        }
    ],
}


@pytest.fixture
def box(tmp_path):
    return Sandbox(tmp_path)


def _set(path: str, value):
    def change(job):
        node = job
        keys = path.split("/")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node.setdefault(k, {})
        node[keys[-1]] = value

    return change


def _drop(path: str):
    def change(job):
        node = job
        keys = path.split("/")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        del node[keys[-1]]

    return change


def _objective(table):
    def change(job):
        job["job"].pop("objective")
        job["objective"] = table

    return change


C = "search/0/parameters/lateral.c"
JOB_CASES = [
    ("method", _set("job/method", "guess"), ["job.method", "'guess'", "frequency"]),
    ("method-number", _set("job/method", 5), ["job.method", "5"]),
    ("objective", _set("job/objective", "comfort"), ["objective", "'comfort'"]),
    ("objective-number", _set("job/objective", 5), ["objective", "5"]),
    ("name-table", _set("job/name", {"a": 1}), ["job.name", "{'a': 1}"]),
    ("unknown-top", _set("searches", []), ["'searches'", "known keys"]),
    ("unknown-job-key", _set("job/colour", 1), ["job.colour"]),
    ("no-search", _drop("search"), ["[[search]]"]),
    ("search-number", _set("search", 5), ["search", "5"]),
    ("search-list-of-numbers", _set("search", [5]), ["search", "5"]),
    ("no-parameters", _drop("search/0/parameters"), ["no parameters"]),
    ("parameter-number", _set(C, 5), ["'lateral.c'", "table", "5"]),
    ("unit-missing", _drop(C + "/unit"), ["'lateral.c'", "'unit' is missing", "N s/m"]),
    ("unit-wrong", _set(C + "/unit", "N/m"), ["'lateral.c'", "'N s/m'", "'N/m'"]),
    ("unit-number", _set(C + "/unit", 5), ["'lateral.c'", "unit", "5"]),
    ("min-missing", _drop(C + "/min"), ["'lateral.c'", "'min'", "N s/m"]),
    ("min-bool", _set(C + "/min", True), ["'lateral.c'", "min", "True", "N s/m"]),
    ("min-text", _set(C + "/min", "1e3"), ["'lateral.c'", "min", "'1e3'", "N s/m"]),
    ("min-nan", _set(C + "/min", float("nan")), ["'lateral.c'", "min", "nan", "N s/m"]),
    ("max-inf", _set(C + "/max", float("inf")), ["'lateral.c'", "max", "inf", "N s/m"]),
    ("min-above-max", _set(C + "/min", 2e5), ["'lateral.c'", "200000 N s/m", "100000 N s/m"]),
    ("min-unphysical", _set(C + "/min", -1.0), ["search 'Ly2'", "damper c", "-1 N s/m"]),
    ("log-text", _set(C + "/log", "yes"), ["'lateral.c'", "log", "'yes'"]),
    (
        "initial-outside",
        _set(C + "/initial", 1e9),
        ["'lateral.c'", "initial", "1000000000.0", "N s/m"],
    ),
    ("initial-text", _set(C + "/initial", "x"), ["'lateral.c'", "initial", "'x'", "N s/m"]),
    ("initial-bool", _set(C + "/initial", True), ["'lateral.c'", "initial", "True", "N s/m"]),
    ("limits-number", _set(C + "/limits", 1), ["'lateral.c'", "limits", "1"]),
    ("limits-damper", _set(C + "/limits", True), ["'lateral.c'", "limits", "'N s/m'"]),
    ("unknown-spec-key", _set(C + "/step", 1), ["'lateral.c'", "'step'"]),
    (
        "no-element",
        _set("search/0/parameters/lateral.zz", {"min": 1, "max": 2, "unit": "kg"}),
        ["layout Ly2 has no element 'zz'"],
    ),
    (
        "not-searchable",
        _set("search/0/parameters/carbody.mass", {"min": 1, "max": 2, "unit": "kg"}),
        ["'carbody.mass'", "can search"],
    ),
    (
        "conicity-unit",
        _set("search/0/parameters/contact.conicity", {"min": 0.1, "max": 0.5, "unit": "m"}),
        ["'contact.conicity'", "'-'", "'m'"],
    ),
    (
        "mu-unit",
        _set("search/0/parameters/contact.mu", {"min": 0.1, "max": 0.5, "unit": "N"}),
        ["'contact.mu'", "'-'", "'N'"],
    ),
    ("layout", _set("search/0/layout", "Ly9"), ["unknown layout 'Ly9'"]),
    ("layout-number", _set("search/0/layout", 4), ["layout", "4"]),
    ("site", _set("search/0/site", "roof"), ["site 'roof'"]),
    ("fixed-number", _set("search/0/fixed", 5), ["fixed", "5"]),
    ("fixed-text-value", _set("search/0/fixed", {"lateral.Ky": "stiff"}), ["Ky", "'stiff'"]),
    ("search-unknown-key", _set("search/0/colour", 1), ["search[0].colour"]),
    ("cma-popsize-1", _set("cma/popsize", 1), ["cma.popsize", "1"]),
    ("cma-popsize-text", _set("cma/popsize", "a"), ["cma.popsize", "'a'"]),
    ("cma-popsize-bool", _set("cma/popsize", True), ["cma.popsize", "True"]),
    ("cma-popsize-fraction", _set("cma/popsize", 2.5), ["cma.popsize", "2.5"]),
    ("cma-sigma0-0", _set("cma/sigma0", 0), ["cma.sigma0", "0"]),
    ("cma-sigma0-2", _set("cma/sigma0", 2.0), ["cma.sigma0", "2"]),
    ("cma-sigma0-text", _set("cma/sigma0", "x"), ["cma.sigma0", "'x'"]),
    ("cma-sigma0-nan", _set("cma/sigma0", float("nan")), ["cma.sigma0", "nan"]),
    ("cma-max-evals-0", _set("cma/max_evals", 0), ["cma.max_evals", "0"]),
    ("cma-max-evals-text", _set("cma/max_evals", "many"), ["cma.max_evals", "'many'"]),
    ("cma-seed-negative", _set("cma/seed", -1), ["cma.seed", "-1"]),
    ("cma-seed-text", _set("cma/seed", "x"), ["cma.seed", "'x'"]),
    ("cma-tolx-negative", _set("cma/tolx", -1.0), ["cma.tolx", "-1"]),
    ("cma-restarts-negative", _set("cma/restarts", -1), ["cma.restarts", "-1"]),
    ("cma-restarts-many", _set("cma/restarts", 1000), ["cma.restarts", "1000"]),
    ("cma-restarts-text", _set("cma/restarts", "x"), ["cma.restarts", "'x'"]),
    ("search-restarts-negative", _set("search/0/restarts", -2), ["search[0].restarts", "-2"]),
    ("cma-unknown", _set("cma/colour", 1), ["cma.colour"]),
    ("cma-number", _set("cma", 5), ["cma", "5"]),
    (
        "grid-speeds-text",
        _set("constraints", {"grid": {"speeds": "x", "conicities": [0.2], "max_ratio": 1.1}}),
        ["constraints.grid.speeds", "'x'", "m/s"],
    ),
    (
        "grid-speeds-empty",
        _set("constraints", {"grid": {"speeds": [], "conicities": [0.2], "max_ratio": 1.1}}),
        ["constraints.grid.speeds", "[]", "m/s"],
    ),
    (
        "grid-speeds-bool",
        _set("constraints", {"grid": {"speeds": [True], "conicities": [0.2], "max_ratio": 1.1}}),
        ["constraints.grid.speeds[0]", "True", "m/s"],
    ),
    (
        "grid-speeds-negative",
        _set("constraints", {"grid": {"speeds": [-3.0], "conicities": [0.2], "max_ratio": 1.1}}),
        ["constraints.grid.speeds", "-3", "m/s"],
    ),
    (
        "grid-conicity",
        _set("constraints", {"grid": {"speeds": [20.0], "conicities": [1.5], "max_ratio": 1.1}}),
        ["constraints.grid.conicities", "1.5"],
    ),
    (
        "grid-ratio-0",
        _set("constraints", {"grid": {"speeds": [20.0], "conicities": [0.2], "max_ratio": 0}}),
        ["constraints.grid.max_ratio", "0"],
    ),
    (
        "grid-no-feasible-default",
        _set(
            "constraints",
            {"grid": {"speeds": [20.0], "conicities": [0.2], "max_ratio": [[0.9]]}},
        ),
        ["constraints.grid.max_ratio[0][0]", "0.9", "no feasible default"],
    ),
    (
        "grid-ratio-shape",
        _set(
            "constraints",
            {"grid": {"speeds": [20.0], "conicities": [0.2], "max_ratio": [[1, 2], [3, 4]]}},
        ),
        ["constraints.grid.max_ratio", "[[1, 2], [3, 4]]"],
    ),
    (
        "grid-missing",
        _set("constraints", {"grid": {"speeds": [20.0]}}),
        ["constraints.grid.conicities", "missing"],
    ),
    ("constraints-unknown", _set("constraints", {"speed": 1}), ["constraints.speed"]),
    ("constraints-number", _set("constraints", 5), ["constraints", "5"]),
    ("grid-number", _set("constraints", {"grid": 5}), ["constraints.grid", "5"]),
    ("sweep-number", _set("sweep", 5), ["sweep", "5"]),
    ("assess-number", _set("assess", 5), ["assess", "5"]),
    ("parameters-number", _set("search/0/parameters", 5), ["search[0].parameters", "5"]),
    ("layouts-number", _set("search/0/layouts", {"longitudinal": 5}), ["layout", "5"]),
    ("base-number", _set("base", 5), ["base", "5"]),
    (
        "base-speed-bool",
        _set("base/simulation/speed", True),
        ["base", "simulation.speed", "True", "m/s"],
    ),
    ("base-track", _set("base/track/kind", "nope"), ["base", "'nope'"]),
    ("objective-twice", _set("objective", {"kind": "P"}), ["job.objective = 'rms'", "'P'"]),
    ("element-no-parameter", _objective({"kind": "element"}), ["objective 'element'", "parameter"]),
    ("target-missing", _objective({"kind": "target_frf"}), ["target_frf", "target"]),
    ("p-no-tracks", _objective({"kind": "P"}), ["objective 'P'", "tracks"]),
    (
        "weighted-term",
        _objective({"kind": "weighted", "terms": {"comfort": 1.0}}),
        ["term 'comfort'"],
    ),
    ("objective-table-number", _set("objective", 5), ["objective", "5"]),
]


@pytest.mark.parametrize("name,change,names", JOB_CASES, ids=[c[0] for c in JOB_CASES])
def test_bad_job_is_refused_before_evaluation(box, name, change, names):
    job = copy.deepcopy(JOB)
    change(job)
    jf = box.write("job.toml", to_toml(job))
    refused(box.call("optimise", jf, "--out", "out", "--workers", "1"), *names)


JOB_FILES = [
    ("not-utf8", b"\xff\xfe[job]\n", ["job file", "not UTF-8"]),
    ("bad-toml", b"[job\n", ["job file", "not valid TOML"]),
    ("binary", bytes(range(256)), ["job file"]),
    ("empty", b"", ["[[search]]"]),
]


@pytest.mark.parametrize("name,content,names", JOB_FILES, ids=[c[0] for c in JOB_FILES])
def test_unreadable_job_file_is_refused(box, name, content, names):
    jf = box.write("job.toml", content)
    refused(box.call("optimise", jf, "--out", "out"), *names)


def test_job_path_that_is_a_folder(box):
    (box.path / "job.toml").mkdir()
    refused(box.call("optimise", "job.toml", "--out", "out"), "job file", "is a folder")


def test_job_path_that_does_not_exist(box):
    refused(box.call("optimise", "nope.toml", "--out", "out"), "job file", "does not exist")


EXECUTOR_OPTIONS = [
    (["--workers", "0"], ["--workers", "0", "processes"]),
    (["--workers", "-3"], ["--workers", "-3"]),
    (["--workers", "100000"], ["--workers", "100000"]),
    (["--workers", "two"], ["--workers", "'two'"]),
    (["--workers", "1.5"], ["--workers", "'1.5'"]),
    (["--scheduler", "nonsense"], ["--scheduler", "'nonsense'", "host:port"]),
    (["--scheduler", "tcp://127.0.0.1"], ["--scheduler", "'tcp://127.0.0.1'", "port"]),
    (["--scheduler", "tcp://127.0.0.1:99999"], ["--scheduler", "99999"]),
    (["--scheduler", "http://127.0.0.1:8786"], ["--scheduler", "'http://127.0.0.1:8786'"]),
    (
        ["--scheduler", "tcp://127.0.0.1:1"],
        ["--scheduler", "'tcp://127.0.0.1:1'", "no Dask scheduler"],
    ),
    (["--scheduler", ""], ["--scheduler"]),
    (["--scheduler", "local", "--threads"], ["--threads", "--scheduler"]),
]


@pytest.mark.parametrize(
    "args,names", EXECUTOR_OPTIONS, ids=[" ".join(a) for a, _ in EXECUTOR_OPTIONS]
)
def test_bad_executor_option_is_refused(box, args, names):
    jf = box.write("job.toml", to_toml(JOB))
    refused(box.call("optimise", jf, "--out", "out", *args), *names)


def test_optimise_out_that_is_a_file(box):
    jf = box.write("job.toml", to_toml(JOB))
    box.write("taken", "x")
    refused(
        box.call("optimise", jf, "--out", "taken", "--workers", "1"),
        "--out",
        "'taken'",
        "is a file",
    )


# ---------------------------------------------------------------- checkpoints


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished job folder with its checkpoint journal (evaluated once)."""
    base = tmp_path_factory.mktemp("job")
    jf = base / "job.toml"
    jf.write_text(to_toml(JOB))
    out = base / "out"
    rc, _, err = cli("optimise", jf, "--out", out, "--workers", "1", "--no-replay")
    assert rc == 0, err
    return jf, out


def _digest(folder: Path) -> dict:
    return {p: hashlib.sha256((folder / p).read_bytes()).hexdigest()
            for p in files_under(folder) if (folder / p).is_file()}  # fmt: skip


def _journal(out: Path) -> list[str]:
    return (out / "checkpoint.jsonl").read_text().splitlines()


def _header(change):
    def f(lines):
        head = json.loads(lines[0])
        change(head)
        return [json.dumps(head), *lines[1:]]

    return f


def _record(i, change):
    def f(lines):
        rec = json.loads(lines[i])
        lines = list(lines)
        lines[i] = json.dumps(change(rec))
        return lines

    return f


MARKER = "railmj-pwned"


class _Payload:
    """Unpickling this runs a command that creates the marker file."""

    def __reduce__(self):
        return (os.system, (f"touch {MARKER}",))


CHECKPOINTS = [
    ("garbage", lambda lines: ["this is not json"], ["not a railmj optimise checkpoint"]),
    ("empty", lambda lines: [], ["not a railmj optimise checkpoint"]),
    (
        "truncated-header",
        lambda lines: [lines[0][: len(lines[0]) // 2]],
        ["not a railmj optimise checkpoint"],
    ),
    ("header-list", lambda lines: ["[1, 2, 3]", *lines[1:]], ["not a railmj optimise checkpoint"]),
    ("header-number", lambda lines: ["42", *lines[1:]], ["not a railmj optimise checkpoint"]),
    (
        "foreign",
        _header(lambda h: h.update(format="someone else's")),
        ["not a railmj optimise checkpoint"],
    ),
    ("version-1", _header(lambda h: h.update(version=1)), ["version 1", "start afresh"]),
    ("version-text", _header(lambda h: h.update(version="2")), ["version '2'"]),
    ("other-job", _header(lambda h: h.update(job="0" * 64)), ["different job"]),
    ("other-pycma", _header(lambda h: h.update(cma="0.0.1")), ["pycma 0.0.1"]),
    ("no-reference", _header(lambda h: h.pop("reference")), ["reference"]),
    ("damaged-middle", lambda lines: [lines[0], "{oops", *lines[1:]], ["line 2", "damaged"]),
    ("record-list", _record(1, lambda r: [1, 2]), ["line 2"]),
    (
        "record-no-results",
        _record(1, lambda r: {k: v for k, v in r.items() if k != "results"}),
        ["line 2", "results"],
    ),
    ("record-x-text", _record(1, lambda r: {**r, "X": "os.system('id')"}), ["line 2", "X"]),
    (
        "record-result-missing-key",
        _record(1, lambda r: {**r, "results": [{"x": [1, 2]}] * len(r["results"])}),
        ["line 2", "objective"],
    ),
    ("record-search-text", _record(1, lambda r: {**r, "search": "0"}), ["line 2", "search"]),
    (
        "record-other-candidates",
        _record(1, lambda r: {**r, "X": [[0.5, 0.5]] * len(r["X"])}),
        ["cannot be replayed"],
    ),
    ("deep-nesting", lambda lines: [lines[0], "[" * 100000 + "]" * 100000, *lines[1:]], ["line 2"]),
    ("nan-header", lambda lines: ["NaN", *lines[1:]], ["not a railmj optimise checkpoint"]),
]


@pytest.mark.parametrize("name,corrupt,names", CHECKPOINTS, ids=[c[0] for c in CHECKPOINTS])
def test_bad_checkpoint_is_refused_on_resume(tmp_path, finished, name, corrupt, names):
    jf, done = finished
    out = tmp_path / "out"
    shutil.copytree(done, out)
    ck = out / "checkpoint.jsonl"
    ck.write_text("\n".join(corrupt(_journal(out))) + "\n")
    before = _digest(out)
    box = Sandbox(tmp_path)
    msg = refused(
        box.call("optimise", jf, "--out", out, "--resume", "--workers", "1", "--no-replay"), *names
    )
    assert "checkpoint" in msg, msg
    assert _digest(out) == before  # nothing written, nothing removed


def test_checkpoint_bytes_that_are_not_text(tmp_path, finished):
    jf, done = finished
    out = tmp_path / "out"
    shutil.copytree(done, out)
    (out / "checkpoint.jsonl").write_bytes(b"\xff\xfe\x00garbage")
    box = Sandbox(tmp_path)
    refused(
        box.call("optimise", jf, "--out", out, "--resume", "--workers", "1"), "checkpoint", "UTF-8"
    )


def test_checkpoint_that_is_a_folder(tmp_path, finished):
    jf, done = finished
    out = tmp_path / "out"
    shutil.copytree(done, out)
    (out / "checkpoint.jsonl").unlink()
    (out / "checkpoint.jsonl").mkdir()
    box = Sandbox(tmp_path)
    refused(
        box.call("optimise", jf, "--out", out, "--resume", "--workers", "1"),
        "checkpoint",
        "is a folder",
    )


@pytest.mark.parametrize("form", ["pickle", "pickle-after-header", "json-reduce"])
def test_a_hostile_checkpoint_cannot_run_code(tmp_path, finished, form):
    """A checkpoint crafted to run a command when unpickled (or a JSON imitation of a
    pickle's reduce) is refused as data; the command never runs."""
    jf, done = finished
    out = tmp_path / "out"
    shutil.copytree(done, out)
    payload = pickle.dumps(_Payload())
    # the payload really is executable (unpickled here in a scratch folder)
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    cwd = os.getcwd()
    os.chdir(scratch)
    try:
        pickle.loads(payload)
    finally:
        os.chdir(cwd)
    assert (scratch / MARKER).exists()
    ck = out / "checkpoint.jsonl"
    if form == "pickle":
        ck.write_bytes(payload)
    elif form == "pickle-after-header":
        ck.write_bytes(_journal(out)[0].encode() + b"\n" + payload + b"\n" + payload + b"\n")
    else:
        head = _journal(out)[0]
        rec = {
            "search": 0,
            "__reduce__": ["os.system", [f"touch {MARKER}"]],
            "X": "__import__('os')",
        }
        ck.write_text(head + "\n" + json.dumps(rec) + "\n")
    box = Sandbox(tmp_path)
    rc, o, err = box.call("optimise", jf, "--out", out, "--resume", "--workers", "1", "--no-replay")
    assert rc == 2, (rc, o, err)
    assert "Traceback" not in err and "checkpoint" in err, err
    assert not (tmp_path / MARKER).exists() and not (out / MARKER).exists()
    assert not Path(MARKER).exists()


def test_the_checkpoint_reader_has_no_code_paths():
    """The journal is read with json alone: no pickle, marshal, eval or exec anywhere in
    the optimiser (its journal module, and every module that hands it records)."""
    import railmj.optimise as opt

    files = sorted(Path(opt.__file__).parent.glob("*.py"))
    assert any(f.name == "journal.py" for f in files)
    for f in files:
        src = f.read_text()
        for bad in ("import pickle", "pickle.load", "marshal", "eval(", "exec(", "yaml.load"):
            assert bad not in src, (f.name, bad)


def test_a_valid_checkpoint_resumes(tmp_path, finished):
    """The base of the cases above: the untouched journal resumes to the same result."""
    jf, done = finished
    out = tmp_path / "out"
    shutil.copytree(done, out)
    rc, _, err = cli("optimise", jf, "--out", out, "--resume", "--workers", "1", "--no-replay")
    assert rc == 0, err
    a = json.loads((done / "summary.json").read_text())["searches"][0]["parameters"]
    b = json.loads((out / "summary.json").read_text())["searches"][0]["parameters"]
    assert a == b


# ------------------------------------------------------------ worker lifetime


def _children(pid: int) -> set[int]:
    """Every descendant of ``pid`` (from /proc)."""
    kids: dict[int, list[int]] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        kids.setdefault(ppid, []).append(int(d.name))
    out, todo = set(), [pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            if c not in out:
                out.add(c)
                todo.append(c)
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM], ids=["kill-9", "term"])
def test_no_worker_outlives_a_killed_job(tmp_path, how):
    """A ``--workers 2`` job killed mid-run (kill -9 or SIGTERM): every one of its worker
    processes is gone within a few seconds (they watch their parent)."""
    job = copy.deepcopy(JOB)
    job["cma"]["max_evals"] = 100000
    job["cma"]["tolx"] = 1e-30
    jf = tmp_path / "job.toml"
    jf.write_text(to_toml(job))
    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "railmj.cli",
            "optimise",
            str(jf),
            "--out",
            str(tmp_path / "o"),
            "--workers",
            "2",
            "--no-replay",
        ],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.time() + 120
        while time.time() < deadline and p.poll() is None:
            if "gen" in p.stderr.readline():
                break
        assert p.poll() is None, "the job ended before it could be killed"
        workers = _children(p.pid)
        assert len(workers) >= 2, workers
        os.kill(p.pid, how)
        p.wait(timeout=30)
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.1)
        left = [w for w in workers if _alive(w)]
        assert not left, f"workers outlived the job: {left}"
    finally:
        if p.poll() is None:
            p.kill()
        for w in _children(p.pid):
            try:
                os.kill(w, signal.SIGKILL)
            except OSError:
                pass
