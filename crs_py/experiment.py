"""Batch experiments: paired trials of several arms, sweeps, resumable results, workers.

An *experiment* runs ``trials`` seeded trials (seeds ``seed0 .. seed0 + trials - 1``)
for every *arm* (a controller and automaton variant, optionally with its own task and
skill files) at every *point* of a sweep grid over scenario parameters. Every arm sees
the same seeded draws at a point (the trials are paired), so arms can be compared draw
by draw (McNemar's exact test).

Trials run on worker processes (each keeps its own Prolog engine, since a process holds
one, and builds a fresh world per trial) or on a Ray cluster. The parent appends each
finished trial to ``results.jsonl`` in the output folder, one line at a time, so a run
killed at any moment loses at most the trials in flight; rerunning the same experiment
skips the trials already in the file.

Typical use::

    from crs_py.experiment import ExperimentSpec, parse_arm, run_experiment

    spec = ExperimentSpec(arms=(parse_arm("crs:new"), parse_arm("scripted")), trials=20)
    report = run_experiment(spec, out_dir="out/exp", workers=2)
    print(report["arms"]["crs:new"]["rate"])
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import multiprocessing as mp
import os
import queue
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crs_py.errors import InputError, ParameterError
from crs_py.scenario import PARAMETERS, Scenario
from crs_py.variants import check_variant

#: Controllers an arm can use.
CONTROLLERS: tuple[str, ...] = ("crs", "scripted")
#: Tasks the scripted baseline knows.
SCRIPTED_TASKS: tuple[str, ...] = ("peg_in_hole",)
#: Name of the per-trial results file in the output folder.
RESULTS_FILE = "results.jsonl"
#: Name of the file that records what the folder's experiment is.
SPEC_FILE = "experiment.json"


# --------------------------------------------------------------------------- arms


@dataclass(frozen=True)
class Arm:
    """One arm of an experiment: what controls the robot.

    Attributes:
        controller: ``"crs"`` (the skill base and the automata) or ``"scripted"``.
        variant: Automaton variant of the crs controller (None for scripted).
        task: The task to run (``peg_in_hole`` by default).
        files: User skill files consulted before the run (crs only).
        label: The arm's name in results and reports.
    """

    controller: str
    variant: str | None = "new"
    task: str = "peg_in_hole"
    files: tuple[str, ...] = ()
    label: str = ""

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise InputError(
                f"arm: unknown controller {self.controller!r} (known: {', '.join(CONTROLLERS)})")
        if self.controller == "scripted":
            if self.task not in SCRIPTED_TASKS:
                raise InputError(
                    f"arm scripted: the scripted controller knows only "
                    f"{', '.join(SCRIPTED_TASKS)}, not {self.task!r}")
            if self.files:
                raise InputError("arm scripted: skill files need the crs controller")
            object.__setattr__(self, "variant", None)
        else:
            object.__setattr__(self, "variant", check_variant(self.variant or "new"))
        if not self.label:
            name = self.controller if self.variant is None else f"{self.controller}:{self.variant}"
            if self.task != "peg_in_hole" or self.files:
                name += f":{self.task}"
            object.__setattr__(self, "label", name)

    @property
    def name(self) -> str:
        """The arm's label (used as its key in results)."""
        return self.label

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "label": self.label,
            "controller": self.controller,
            "variant": self.variant,
            "task": self.task,
            "files": list(self.files),
        }


def parse_arm(text: str, task: str = "peg_in_hole", files: Sequence[str] = ()) -> Arm:
    """An arm from its command-line form.

    Forms: ``crs:VARIANT`` (e.g. ``crs:new``, ``crs:legacy``), ``crs`` (variant new),
    ``scripted``, and ``crs:VARIANT:TASK[:FILE[+FILE...]]`` for a user task and files.
    ``task`` and ``files`` are the defaults of the forms that name none.

    Raises:
        InputError: Unknown controller, empty field or a bad combination.
    """
    parts = text.strip().split(":")
    if not parts[0]:
        raise InputError(f"--arms: empty arm in {text!r}")
    controller = parts[0]
    if controller == "scripted":
        if len(parts) > 1:
            raise InputError(f"--arms: {text!r}: the scripted arm takes no variant")
        return Arm("scripted", None, task="peg_in_hole")
    variant = parts[1] if len(parts) > 1 and parts[1] else "new"
    arm_task = parts[2] if len(parts) > 2 and parts[2] else task
    arm_files = tuple(f for f in parts[3].split("+") if f) if len(parts) > 3 else tuple(files)
    if len(parts) > 4:
        raise InputError(f"--arms: {text!r} has more than 4 fields (crs:VARIANT:TASK:FILES)")
    return Arm(controller, variant, task=arm_task, files=arm_files)


# --------------------------------------------------------------------------- sweeps


def parse_sweep(text: str) -> tuple[str, tuple[str, ...]]:
    """A sweep axis from ``key=v1,v2,...`` (``;`` separates values of 3-vector keys).

    Each value is checked against the parameter's rules.

    Raises:
        ParameterError: Unknown key, no values, or a value the scenario refuses.
    """
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ParameterError(key or text, f"--sweep expects key=v1,v2,..., got {text!r}")
    if key not in PARAMETERS:
        Scenario.from_overrides([f"{key}=0"])  # raises the unknown-key error with a suggestion
    vector = PARAMETERS[key].kind == "vec3"
    sep_char = ";" if vector or ";" in rest else ","
    values = tuple(v.strip() for v in rest.split(sep_char) if v.strip())
    if not values:
        raise ParameterError(key, f"--sweep {key}: no values in {text!r}")
    if key == "seed":
        raise ParameterError(key, "--sweep seed: seeds are set by --trials and --seed0")
    for value in values:
        Scenario.from_overrides([f"{key}={value}"])
    return key, values


def grid_points(sweeps: Sequence[tuple[str, Sequence[str]]]) -> list[tuple[tuple[str, str], ...]]:
    """Every point of the grid of the sweep axes (one empty point without sweeps)."""
    if not sweeps:
        return [()]
    keys = [k for k, _ in sweeps]
    return [tuple(zip(keys, combo)) for combo in itertools.product(*(v for _, v in sweeps))]


def point_label(point: Sequence[tuple[str, str]]) -> str:
    """The point as text: ``noise_n=0.5 spike_rate=0.01`` (``defaults`` when empty)."""
    return " ".join(f"{k}={v}" for k, v in point) if point else "defaults"


# --------------------------------------------------------------------------- spec


@dataclass(frozen=True)
class ExperimentSpec:
    """What an experiment runs.

    Attributes:
        arms: The arms, compared on the same draws.
        trials: Trials per arm and point.
        seed0: The first seed.
        overrides: ``key=value`` scenario overrides common to every trial.
        sweeps: Sweep axes ``(key, values)``; the grid of all combinations is run.
        time_limit_s: Task time limit of crs arms, s (None: the scheduler's default).
    """

    arms: tuple[Arm, ...]
    trials: int = 20
    seed0: int = 0
    overrides: tuple[str, ...] = ()
    sweeps: tuple[tuple[str, tuple[str, ...]], ...] = ()
    time_limit_s: float | None = None

    def __post_init__(self) -> None:
        if not self.arms:
            raise InputError("--arms: at least one arm is needed")
        labels = [a.label for a in self.arms]
        if len(set(labels)) != len(labels):
            raise InputError(f"--arms: arms named twice: {labels}")
        if self.trials < 1:
            raise InputError(f"--trials must be >= 1, got {self.trials}")
        if self.seed0 < 0:
            raise InputError(f"--seed0 must be >= 0, got {self.seed0}")
        if self.time_limit_s is not None and not self.time_limit_s > 0:
            raise InputError(f"--time-limit must be > 0 s, got {self.time_limit_s}")
        swept = [k for k, _ in self.sweeps]
        if len(set(swept)) != len(swept):
            raise InputError(f"--sweep: a key swept twice: {swept}")
        Scenario.from_overrides(list(self.overrides))  # validates the common overrides

    def points(self) -> list[tuple[tuple[str, str], ...]]:
        """The sweep grid's points."""
        return grid_points(self.sweeps)

    def seeds(self) -> range:
        """The trials' seeds."""
        return range(self.seed0, self.seed0 + self.trials)

    def fingerprint(self) -> str:
        """A digest of what makes results comparable (not trials or seed0)."""
        text = json.dumps(
            {"arms": [a.to_dict() for a in self.arms], "overrides": list(self.overrides),
             "time_limit_s": self.time_limit_s},
            sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {
            "arms": [a.to_dict() for a in self.arms],
            "trials": self.trials,
            "seed0": self.seed0,
            "overrides": list(self.overrides),
            "sweeps": [[k, list(v)] for k, v in self.sweeps],
            "time_limit_s": self.time_limit_s,
            "fingerprint": self.fingerprint(),
        }


@dataclass(frozen=True)
class Job:
    """One trial to run: an arm at a point with a seed."""

    arm: Arm
    point: tuple[tuple[str, str], ...]
    seed: int
    overrides: tuple[str, ...]
    time_limit_s: float | None

    @property
    def key(self) -> str:
        """The trial's identity in the results file."""
        return trial_key(self.arm.label, self.point, self.seed)

    def scenario(self) -> Scenario:
        """The trial's scenario: common overrides, then the point, then the seed."""
        pairs = list(self.overrides) + [f"{k}={v}" for k, v in self.point] + [f"seed={self.seed}"]
        return Scenario.from_overrides(pairs)


def trial_key(arm: str, point: Sequence[tuple[str, str]], seed: int) -> str:
    """The identity of one trial: arm, point and seed."""
    return f"{arm}|{point_label(point)}|{seed}"


def jobs_of(spec: ExperimentSpec) -> list[Job]:
    """Every trial of ``spec``, interleaved (seed-major) so that a partial run is balanced."""
    return [
        Job(arm, point, seed, spec.overrides, spec.time_limit_s)
        for seed in spec.seeds()
        for point in spec.points()
        for arm in spec.arms
    ]


# --------------------------------------------------------------------------- one trial


@dataclass
class TrialRunner:
    """Runs trials in one process, keeping a Prolog Session across trials.

    A process holds one Prolog engine, so the runner keeps one Session for the
    current arm's skill files and reopens it only when the files change (the
    scripted baseline needs none open: its world reads the part facts itself).
    """

    _session: Any = None
    _files: tuple[str, ...] | None = None

    def run(self, job: Job) -> dict[str, Any]:
        """Run one trial and return its JSON-ready record (never raises for a failed run)."""
        started = time.perf_counter()
        scenario = job.scenario()
        record: dict[str, Any] = {
            "key": job.key,
            "arm": job.arm.label,
            "point": dict(job.point),
            "seed": job.seed,
        }
        try:
            if job.arm.controller == "scripted":
                self.close()
                from crs_py.scripted import run_scripted

                result = run_scripted(scenario, trace=False)
            else:
                from crs_py.scheduler import SchedulerConfig, run_task

                session = self._session_for(job.arm.files)
                config = None
                if job.time_limit_s is not None:
                    config = SchedulerConfig(task_time_limit_s=job.time_limit_s)
                result = run_task(session, job.arm.task, scenario,
                                  variant=job.arm.variant or "new", config=config, trace=False)
        except InputError as exc:
            # Bad input is the experiment's error, not a trial's outcome: nothing is recorded.
            raise InputError(f"trial {job.key}: {exc}") from exc
        else:
            record.update(
                success=bool(result.success),
                reason=str(result.reason),
                sim_time_s=round(float(result.sim_time_s), 6),
                peak_force_n=round(float(result.peak_force_n), 4),
                peak_true_force_n=_maybe_round(getattr(result, "peak_true_force_n", None)),
                insertion_depth_mm=round(float(result.insertion_depth_mm), 4),
            )
        record["wall_s"] = round(time.perf_counter() - started, 3)
        return record

    def _session_for(self, files: tuple[str, ...]) -> Any:
        if self._session is not None and self._files == files:
            return self._session
        self.close()
        from crs_py.session import Session

        self._session = Session(list(files)) if files else Session()
        self._files = files
        return self._session

    def close(self) -> None:
        """Close the Session, if one is open."""
        if self._session is not None:
            self._session.close()
        self._session = None
        self._files = None


def _maybe_round(value: Any) -> float | None:
    return None if value is None else round(float(value), 4)


# --------------------------------------------------------------------------- backends

#: A backend runs jobs and yields their records as they finish.
Backend = Callable[[Sequence[Job], int], Iterator[dict[str, Any]]]


def _worker_main(jobs: Any, results: Any) -> None:
    """Worker process: run jobs from ``jobs`` until a None arrives, put records on ``results``."""
    runner = TrialRunner()
    try:
        while True:
            job = jobs.get()
            if job is None:
                break
            try:
                results.put(runner.run(job))
            except InputError as exc:
                results.put({"key": job.key, "input_error": str(exc)})
            except Exception as exc:  # a crash of one trial must not hang the parent
                results.put({"key": job.key, "crash": f"{type(exc).__name__}: {exc}"})
    except KeyboardInterrupt:
        pass
    finally:
        runner.close()


def local_backend(jobs: Sequence[Job], workers: int) -> Iterator[dict[str, Any]]:
    """Run ``jobs`` on ``workers`` local processes (spawned: each starts its own engine).

    With one worker the jobs run in this process instead (no Session may be open here).
    """
    if workers <= 1:
        runner = TrialRunner()
        try:
            for job in jobs:
                yield runner.run(job)
        finally:
            runner.close()
        return
    ctx = mp.get_context("spawn")
    job_q: Any = ctx.Queue()
    result_q: Any = ctx.Queue()
    for job in jobs:
        job_q.put(job)
    procs = [ctx.Process(target=_worker_main, args=(job_q, result_q), daemon=True)
             for _ in range(min(workers, max(1, len(jobs))))]
    for proc in procs:
        job_q.put(None)
        proc.start()
    try:
        done = 0
        while done < len(jobs):
            try:
                record = result_q.get(timeout=1.0)
            except queue.Empty:
                if not any(p.is_alive() for p in procs):
                    raise InputError("experiment: every worker process ended early") from None
                continue
            done += 1
            if "input_error" in record:
                raise InputError(record["input_error"])
            if "crash" in record:
                raise RuntimeError(f"experiment: trial {record['key']} crashed: {record['crash']}")
            yield record
    finally:
        for proc in procs:
            if proc.is_alive():
                proc.terminate()
        for proc in procs:
            proc.join(timeout=5)


def ray_backend(address: str | None = None) -> Backend:
    """A backend that runs jobs on a Ray cluster, one long-lived actor per worker.

    Args:
        address: The cluster's address (None: start or join a local cluster).

    Raises:
        InputError: Ray is not installed (``pip install '.[cluster]'``).
    """
    try:
        import ray
    except ImportError:
        raise InputError("--backend ray needs Ray: pip install 'crs[cluster]' (or '.[cluster]')") from None

    def run(jobs: Sequence[Job], workers: int) -> Iterator[dict[str, Any]]:
        started_here = not ray.is_initialized()
        if started_here:
            ray.init(address=address, include_dashboard=False, log_to_driver=False,
                     configure_logging=False)
        actor_cls: Any = ray.remote(num_cpus=1)(_RayWorker)
        actors: list[Any] = [actor_cls.remote() for _ in range(max(1, min(workers, len(jobs))))]
        try:
            pending: dict[Any, Any] = {}
            todo = list(jobs)
            idle = list(actors)
            while todo or pending:
                while todo and idle:
                    actor = idle.pop()
                    pending[actor.run.remote(todo.pop(0))] = actor
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    idle.append(pending.pop(ref))
                    yield ray.get(ref)
        finally:
            for actor in actors:
                ray.kill(actor)
            if started_here:
                ray.shutdown()

    return run


class _RayWorker:
    """The Ray actor: a :class:`TrialRunner` that lives as long as the experiment."""

    def __init__(self) -> None:
        self.runner = TrialRunner()

    def run(self, job: Job) -> dict[str, Any]:
        """Run one trial."""
        return self.runner.run(job)


# --------------------------------------------------------------------------- results file


def read_results(path: Path) -> dict[str, dict[str, Any]]:
    """The trials in a results file by key; a torn last line (a killed run) is cut off.

    Raises:
        InputError: A line before the last is not a trial record.
    """
    if not path.exists():
        return {}
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        cut = data.rfind(b"\n") + 1
        with path.open("r+b") as fh:
            fh.truncate(cut)
        data = data[:cut]
    records: dict[str, dict[str, Any]] = {}
    for number, line in enumerate(data.decode().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
            key = record["key"]
        except (json.JSONDecodeError, KeyError, TypeError):
            raise InputError(f"{path}:{number}: not a trial record") from None
        records[key] = record
    return records


def _prepare_folder(spec: ExperimentSpec, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    spec_path = out / SPEC_FILE
    if spec_path.exists():
        try:
            old = json.loads(spec_path.read_text())
        except json.JSONDecodeError:
            raise InputError(f"{spec_path}: not an experiment description") from None
        if old.get("fingerprint") != spec.fingerprint():
            raise InputError(
                f"{out} holds another experiment (other arms, overrides or time limit; "
                f"see {spec_path}); use another --out folder")
    tmp = spec_path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(spec.to_dict(), indent=1) + "\n")
    os.replace(tmp, spec_path)


# --------------------------------------------------------------------------- statistics


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (scipy's ``binomtest``).

    Raises:
        InputError: ``n < 1`` or ``successes`` outside ``0..n``.
    """
    from scipy.stats import binomtest

    if n < 1 or not 0 <= successes <= n:
        raise InputError(f"wilson_interval needs 0 <= successes <= n and n >= 1, got {successes}/{n}")
    ci = binomtest(successes, n).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value from the discordant pair counts.

    Args:
        only_a: Pairs where arm A succeeded and arm B failed.
        only_b: Pairs where arm B succeeded and arm A failed.
    """
    from scipy.stats import binomtest

    n = only_a + only_b
    if n == 0:
        return 1.0
    return float(binomtest(only_a, n, 0.5).pvalue)


def _cell(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    n = len(records)
    ok = sum(1 for r in records if r["success"])
    lo, hi = wilson_interval(ok, n)
    times = [float(r["sim_time_s"]) for r in records if r.get("sim_time_s") is not None]
    peaks = [float(r["peak_force_n"]) for r in records if r.get("peak_force_n") is not None]
    true_peaks = [float(r["peak_true_force_n"]) for r in records
                  if r.get("peak_true_force_n") is not None]
    reasons = Counter(str(r["reason"]) for r in records if not r["success"])
    return {
        "trials": n,
        "successes": ok,
        "rate": round(ok / n, 4),
        "ci95": [round(lo, 4), round(hi, 4)],
        "mean_sim_time_s": round(sum(times) / len(times), 3) if times else None,
        "max_sim_time_s": round(max(times), 3) if times else None,
        "mean_peak_force_n": round(sum(peaks) / len(peaks), 3) if peaks else None,
        "max_peak_force_n": round(max(peaks), 3) if peaks else None,
        "max_peak_true_force_n": round(max(true_peaks), 3) if true_peaks else None,
        "failures": dict(reasons.most_common()),
    }


def summarise(spec: ExperimentSpec, records: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """The report of an experiment from its trial records.

    Returns:
        ``{"spec", "points": [{"point", "arms": {arm: cell}, "paired": [...]}],
        "arms": {arm: cell}}``; the top-level ``arms`` pools every point.
        A cell has ``trials``, ``successes``, ``rate``, ``ci95`` (Wilson),
        times (s), peak forces (N) and ``failures`` (reason -> count). ``paired``
        compares every two arms draw by draw: ``both``, ``only_a``, ``only_b``,
        ``neither`` and McNemar's exact ``p_value``.
    """
    points_out: list[dict[str, Any]] = []
    pooled: dict[str, list[Mapping[str, Any]]] = {a.label: [] for a in spec.arms}
    for point in spec.points():
        by_arm: dict[str, dict[int, Mapping[str, Any]]] = {}
        for arm in spec.arms:
            by_arm[arm.label] = {
                seed: records[trial_key(arm.label, point, seed)]
                for seed in spec.seeds()
                if trial_key(arm.label, point, seed) in records
            }
            pooled[arm.label].extend(by_arm[arm.label].values())
        cells = {a: _cell(list(rs.values())) for a, rs in by_arm.items() if rs}
        paired = []
        for a, b in itertools.combinations([arm.label for arm in spec.arms], 2):
            seeds = sorted(set(by_arm[a]) & set(by_arm[b]))
            both = sum(1 for s in seeds if by_arm[a][s]["success"] and by_arm[b][s]["success"])
            only_a = sum(1 for s in seeds if by_arm[a][s]["success"] and not by_arm[b][s]["success"])
            only_b = sum(1 for s in seeds if not by_arm[a][s]["success"] and by_arm[b][s]["success"])
            paired.append({
                "a": a, "b": b, "pairs": len(seeds), "both": both, "only_a": only_a,
                "only_b": only_b, "neither": len(seeds) - both - only_a - only_b,
                "p_value": round(mcnemar_exact(only_a, only_b), 6),
            })
        points_out.append({"point": dict(point), "label": point_label(point),
                           "arms": cells, "paired": paired})
    return {
        "spec": spec.to_dict(),
        "points": points_out,
        "arms": {a: _cell(rs) for a, rs in pooled.items() if rs},
    }


# --------------------------------------------------------------------------- the run


@dataclass
class Progress:
    """Progress of a running experiment (for a progress bar or a test's observer)."""

    total: int
    done: int = 0
    skipped: int = 0
    started_s: float = field(default_factory=time.perf_counter)


def run_experiment(
    spec: ExperimentSpec,
    out_dir: str | os.PathLike[str] | None = None,
    *,
    workers: int | None = None,
    backend: Backend | None = None,
    progress: bool = False,
    on_record: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Run every trial of ``spec`` not yet in ``out_dir``'s results, and summarise.

    Args:
        spec: The experiment.
        out_dir: Folder for ``results.jsonl``, ``experiment.json`` and, from
            :func:`write_report`, the report; None keeps the results in memory.
        workers: Worker processes (default: one per core).
        backend: How trials run (default :func:`local_backend`).
        progress: Show a progress bar with rate and ETA on stderr.
        on_record: Called with each trial's record as it is written.

    Returns:
        The :func:`summarise` report.

    Raises:
        InputError: A bad spec, or an output folder that holds another experiment.
    """
    workers = workers if workers is not None else (os.cpu_count() or 1)
    if workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    jobs = jobs_of(spec)
    for job in {(j.arm.label, j.point): j for j in jobs}.values():
        job.scenario()  # every point's scenario is valid before anything runs
    records: dict[str, dict[str, Any]] = {}
    results_path: Path | None = None
    if out_dir is not None:
        out = Path(out_dir)
        _prepare_folder(spec, out)
        results_path = out / RESULTS_FILE
        records = read_results(results_path)
    todo = [j for j in jobs if j.key not in records]
    run = backend if backend is not None else local_backend
    bar = _progress_bar(len(jobs), len(jobs) - len(todo)) if progress else None
    fh = results_path.open("a", encoding="utf-8") if results_path is not None else None
    try:
        if todo:
            for record in run(todo, workers):
                records[record["key"]] = record
                if fh is not None:
                    fh.write(json.dumps(record, sort_keys=True) + "\n")
                    fh.flush()
                    os.fsync(fh.fileno())
                if on_record is not None:
                    on_record(record)
                if bar is not None:
                    bar.update(1)
    finally:
        if fh is not None:
            fh.close()
        if bar is not None:
            bar.close()
    return summarise(spec, records)


def _progress_bar(total: int, done: int) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="trial", file=sys.stderr,
                dynamic_ncols=True, smoothing=0.1, desc="trials")


# --------------------------------------------------------------------------- report


def format_report(report: Mapping[str, Any]) -> str:
    """The report as a plain-text table (one block per sweep point)."""
    lines: list[str] = []
    spec = report["spec"]
    lines.append(f"{spec['trials']} paired trials per arm and point, seeds "
                 f"{spec['seed0']}..{spec['seed0'] + spec['trials'] - 1}")
    for point in report["points"]:
        lines.append(f"[{point['label']}]")
        for arm, cell in point["arms"].items():
            lo, hi = cell["ci95"]
            lines.append(
                f"  {arm:24s} {cell['successes']:4d}/{cell['trials']:<4d} = {100 * cell['rate']:5.1f}%"
                f"  (95% CI {100 * lo:5.1f}-{100 * hi:5.1f}%)  mean {cell['mean_sim_time_s']} s,"
                f" peak {cell['max_peak_force_n']} N")
            for reason, count in cell["failures"].items():
                lines.append(f"      {count:4d} x {reason}")
        for pair in point["paired"]:
            lines.append(
                f"  {pair['a']} vs {pair['b']}: only {pair['a']} {pair['only_a']}, only "
                f"{pair['b']} {pair['only_b']} of {pair['pairs']} pairs, McNemar p = {pair['p_value']:.4g}")
    return "\n".join(lines)


def write_report(report: Mapping[str, Any], out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write ``summary.json``, ``report.md`` and, for a sweep, ``sweep.png`` into ``out_dir``.

    Each file is written to a temporary name and renamed, so none is ever half-written.

    Returns:
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [_atomic_write(out / "summary.json", json.dumps(report, sort_keys=True) + "\n")]
    plot_name = None
    sweeps = report["spec"]["sweeps"]
    if sweeps:
        plot_path = out / "sweep.png"
        plot_sweep(report, plot_path)
        written.append(plot_path)
        plot_name = plot_path.name
    written.append(_atomic_write(out / "report.md", markdown_report(report, plot_name)))
    return written


def _atomic_write(path: Path, text: str) -> Path:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path


def markdown_report(report: Mapping[str, Any], plot_name: str | None = None) -> str:
    """The report as Markdown: one table row per point and arm, paired tests, the plot."""
    spec = report["spec"]
    lines = [
        "# Experiment report",
        "",
        f"{spec['trials']} paired trials per arm and point (seeds {spec['seed0']}.."
        f"{spec['seed0'] + spec['trials'] - 1}); overrides: "
        f"{', '.join(spec['overrides']) or 'none'}.",
        "",
        "| point | arm | success | 95% CI | mean time (s) | max peak force (N) | failures |",
        "|---|---|---|---|---|---|---|",
    ]
    for point in report["points"]:
        for arm, cell in point["arms"].items():
            lo, hi = cell["ci95"]
            fails = "; ".join(f"{c} x {r}" for r, c in cell["failures"].items()) or "-"
            lines.append(
                f"| {point['label']} | {arm} | {cell['successes']}/{cell['trials']} "
                f"({100 * cell['rate']:.1f}%) | {100 * lo:.1f}-{100 * hi:.1f}% | "
                f"{cell['mean_sim_time_s']} | {cell['max_peak_force_n']} | {fails} |")
    lines += ["", "Paired comparisons (McNemar's exact test on the discordant pairs):", "",
              "| point | A | B | only A | only B | pairs | p |", "|---|---|---|---|---|---|---|"]
    for point in report["points"]:
        for pair in point["paired"]:
            lines.append(f"| {point['label']} | {pair['a']} | {pair['b']} | {pair['only_a']} | "
                         f"{pair['only_b']} | {pair['pairs']} | {pair['p_value']:.4g} |")
    if plot_name:
        lines += ["", f"![success rate against the swept value]({plot_name})"]
    return "\n".join(lines) + "\n"


def plot_sweep(report: Mapping[str, Any], path: str | os.PathLike[str]) -> None:
    """Plot success rate (with Wilson intervals) against the first swept key, a line per arm.

    With more than one swept key, each combination of the other keys gets its own
    line per arm.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweeps = report["spec"]["sweeps"]
    key = sweeps[0][0]
    series: dict[str, list[tuple[float, float, float, float]]] = {}
    for point in report["points"]:
        x_text = point["point"][key]
        x = _as_number(x_text)
        rest = " ".join(f"{k}={v}" for k, v in point["point"].items() if k != key)
        for arm, cell in point["arms"].items():
            name = f"{arm} {rest}".strip()
            lo, hi = cell["ci95"]
            series.setdefault(name, []).append((x, cell["rate"], lo, hi))
    fig, ax = plt.subplots(figsize=(7.0, 4.2), dpi=110)
    for name, pts in series.items():
        pts.sort()
        xs = [p[0] for p in pts]
        rates = [p[1] for p in pts]
        err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
        ax.errorbar(xs, rates, yerr=err, marker="o", capsize=3, label=name)
    ax.set_xlabel(key)
    ax.set_ylabel("success rate (95% Wilson interval)")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    trials = report["spec"]["trials"]
    ax.set_title(f"success against {key}, {trials} paired trials a point")
    fig.tight_layout()
    tmp = Path(path).with_name(Path(path).name + ".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, path)


def _as_number(text: str) -> float:
    """A swept value as a number for the plot's x axis (a vector's largest component)."""
    values = [float(v) for v in text.replace(";", ",").split(",") if v.strip()]
    if not values:
        return math.nan
    return max(values, key=abs) if len(values) > 1 else values[0]


def iter_records(path: str | os.PathLike[str]) -> Iterable[dict[str, Any]]:
    """The trial records of a results file, in file order."""
    return read_results(Path(path)).values()


__all__ = [
    "Arm",
    "ExperimentSpec",
    "Job",
    "TrialRunner",
    "format_report",
    "grid_points",
    "jobs_of",
    "local_backend",
    "markdown_report",
    "mcnemar_exact",
    "parse_arm",
    "parse_sweep",
    "plot_sweep",
    "ray_backend",
    "read_results",
    "run_experiment",
    "summarise",
    "trial_key",
    "wilson_interval",
    "write_report",
]

