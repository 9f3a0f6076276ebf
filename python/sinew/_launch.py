"""sinew.run and sinew.experiment: the real master and workers (the same
programs as the command line), with progress as generations are recorded,
returning the opened run or study. Ctrl-C (a notebook's interrupt) stops the
run as Ctrl-C at the terminal does: it ends cleanly after its checkpoint,
and sinew.run(resume=DIR), like `sinew run --resume DIR`, continues it."""

import io
import pathlib
import signal
import subprocess
import tempfile
import time

import pandas
import yaml

from . import _files, _programs
from ._evaluate import _overrides, load_config
from ._runs import Run, Study
from ._sinew import ConfigError, Error

try:  # a progress bar when tqdm is installed (python3-tqdm); never needed
    from tqdm.auto import tqdm as _tqdm
except ImportError:  # pragma: no cover - depends on the machine
    _tqdm = None

_EXIT_USAGE = 2
_EXIT_INTERRUPTED = 130


class _Rows:
    """The rows of one generations.csv not yet reported: those of a
    generation after the last one reported (a resumed run rewrites the rows
    after its checkpoint; each generation is reported once)."""

    def __init__(self, path, after=-1):
        self.path = path
        self.after = after
        self.size = -1

    def new(self):
        try:
            size = self.path.stat().st_size
        except FileNotFoundError:
            return []
        if size == self.size:
            return []
        self.size = size
        text = self.path.read_bytes()
        text = text[:text.rfind(b"\n") + 1]  # whole lines only: the last may be being written
        try:
            table = pandas.read_csv(io.BytesIO(text))
        except (pandas.errors.EmptyDataError, pandas.errors.ParserError):
            return []  # look again later
        rows = [row for _, row in table[table["generation"] > self.after].iterrows()]
        if rows:
            self.after = int(rows[-1]["generation"])
        return rows


def _fail(code, output):
    lines = [line for line in output.splitlines() if line.strip()]
    last = lines[-1] if lines else f"exited with status {code}"
    for prefix in ("sinew: ", "error: "):
        if last.startswith(prefix):
            last = last[len(prefix):]
    raise (ConfigError if code == _EXIT_USAGE else Error)(last)


def _start_and_follow(args, watch, on_rows, tick=0.2):
    """Starts `sinew ARGS`, calls on_rows(name, rows) as watch() finds new
    generations, and returns once it ends. On KeyboardInterrupt it sends the
    program SIGINT, waits for it to stop cleanly and raises again."""
    with tempfile.TemporaryFile(mode="w+") as output:
        # A session of its own: a terminal's Ctrl-C reaches it once, from here.
        proc = subprocess.Popen([_programs.SINEW, *map(str, args)], stdout=output,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            while proc.poll() is None:
                for name, rows in watch():
                    on_rows(name, rows)
                time.sleep(tick)
        except KeyboardInterrupt:
            proc.send_signal(signal.SIGINT)
            proc.wait()
            raise
        except BaseException:
            proc.kill()
            proc.wait()
            raise
        for name, rows in watch():
            on_rows(name, rows)
        output.seek(0)
        text = output.read()
    if proc.returncode == _EXIT_INTERRUPTED:
        raise KeyboardInterrupt(f"sinew was interrupted: {text.strip().splitlines()[-1:]}")
    if proc.returncode != 0:
        _fail(proc.returncode, text)
    return text


def _bar(total, desc, use):
    if use and _tqdm is not None:
        return _tqdm(total=total, desc=desc, unit="gen")
    return None


def run(config=None, overrides=None, *, workers=None, out=None, generations=None, seed=None,
        resume=None, progress=None, bar=True, args=()):
    """Runs one experiment with `sinew run` and returns the opened sinew.Run.

    config: a config file or a config dict; overrides: {"ga.population": 50}
    or ["ga.population=50"] (--set); workers: local worker processes
    (default: one per core); out: the run directory (default
    runs/NAME-TIMESTAMP, as sinew run names it); generations, seed: as
    --generations and --seed. resume=DIR continues an interrupted run (with
    generations=N, extends it to N). progress(row) is called for every
    generation recorded, row a pandas Series of generations.csv; a tqdm bar
    is shown when tqdm is installed and bar is true. args: more flags of
    `sinew run`.
    """
    if resume is not None:
        if config is not None or overrides or out is not None or seed is not None:
            raise ConfigError("resume takes the run's own config: give no config, overrides, "
                              "seed or out with it (generations=N extends a run to N)")
        out = pathlib.Path(resume)
        resolved = Run(out).config
        argv = ["run", "--resume", out]
    else:
        if config is None:
            raise ConfigError("run: give a config (a file or a dict), or resume=RUN_DIR")
        resolved = load_config(config, overrides)
        if out is None:
            out = pathlib.Path("runs") / f"{resolved['name']}-{time.strftime('%Y%m%d-%H%M%S')}"
        out = pathlib.Path(out)
        if out.exists():
            raise ConfigError(f"{out}: already exists (a run is never overwritten; "
                              "resume=DIR continues one)")
        argv = ["run", "--out", out]
        for o in _overrides(overrides):
            argv += ["--set", o]
        if seed is not None:
            argv += ["--seed", int(seed)]
    if generations is not None:
        argv += ["--generations", int(generations)]
    if workers is not None:
        argv += ["--workers", int(workers)]
    argv += ["-q", *args]
    total = int(generations if generations is not None else resolved.get("generations", 0))

    with tempfile.TemporaryDirectory() as tmp:
        if resume is None:
            if isinstance(config, dict):
                path = pathlib.Path(tmp) / "config.yaml"
                path.write_text(yaml.safe_dump(config, sort_keys=False))
                config = path
            argv.insert(1, config)
        done = len(Run(out).generations) if resume is not None else 0
        rows = _Rows(out / _files.GENERATIONS, after=done - 1)
        shown = _bar(total, str(out.name), bar)
        if shown is not None and done:
            shown.update(done)

        def on_rows(_, new):
            for row in new:
                if progress is not None:
                    progress(row)
                if shown is not None:
                    shown.update(1)

        try:
            _start_and_follow(argv, lambda: [(out, rows.new())], on_rows)
        finally:
            if shown is not None:
                shown.close()
    return Run(out)


def experiment(plan, *, out=None, workers=None, replicates=None, generations=None,
               overrides=None, progress=None, bar=True, args=()):
    """Runs a study with `sinew experiment PLAN` and returns the opened
    sinew.Study. out: the study directory (default studies/NAME, as sinew
    experiment names it); running it again on an interrupted study continues
    it. replicates, generations, overrides: as --replicates, --generations and
    --set of every treatment. progress(run_dir, row) is called for every
    generation any of its runs records."""
    plan = pathlib.Path(plan)
    if not plan.is_file():
        raise ConfigError(f"{plan}: no such file")
    if out is None:
        try:
            name = (yaml.safe_load(plan.read_text()) or {}).get("name", plan.stem)
        except yaml.YAMLError as e:
            raise ConfigError(f"{plan}: not YAML: {str(e).splitlines()[0]}") from None
        out = pathlib.Path("studies") / str(name)
    out = pathlib.Path(out)
    argv = ["experiment", plan, "--out", out, "-q"]
    for o in _overrides(overrides):
        argv += ["--set", o]
    if replicates is not None:
        argv += ["--replicates", int(replicates)]
    if generations is not None:
        argv += ["--generations", int(generations)]
    if workers is not None:
        argv += ["--workers", int(workers)]
    argv += list(args)

    followed = {}

    def watch():
        found = []
        for path in sorted(out.glob(f"*/seed_*/{_files.GENERATIONS}")):
            rows = followed.setdefault(path, _Rows(path))
            found.append((path.parent, rows.new()))
        return found

    shown = _bar(None, str(out.name), bar)

    def on_rows(run_dir, new):
        for row in new:
            if progress is not None:
                progress(run_dir, row)
            if shown is not None:
                shown.update(1)

    try:
        _start_and_follow(argv, watch, on_rows)
    finally:
        if shown is not None:
            shown.close()
    return Study(out)


__all__ = ["experiment", "run"]
