"""Reading finished (or running) runs and studies: open_run, open_study."""

import json
import pathlib

import pandas
import yaml

from . import _files
from ._sinew import ConfigError, load_config


def _frame(path):
    """A CSV file as a DataFrame; an empty one if the run did not write it
    (species.csv outside NEAT, failures.csv without failures,
    individuals.csv without record_individuals)."""
    if not path.exists():
        return pandas.DataFrame()
    try:
        return pandas.read_csv(path)
    except pandas.errors.EmptyDataError:
        return pandas.DataFrame()
    except (pandas.errors.ParserError, UnicodeDecodeError) as e:
        raise ConfigError(f"{path}: not a CSV table: {str(e).splitlines()[0]}") from None


class Champion:
    """A champion record (champions/gen_NNNNN.json, v1.ChampionRecord): the
    generation's best individual, its genome, evaluation seed, fitness,
    outcome and metrics. Pass it to sinew.evaluate to re-evaluate it."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        try:
            self.json = self.path.read_text()
        except OSError as e:
            raise ConfigError(f"{self.path}: cannot open file ({e.strerror})") from None
        try:
            record = json.loads(self.json)
        except json.JSONDecodeError as e:
            raise ConfigError(f"{self.path}: not a ChampionRecord in JSON: {e}") from None
        if not isinstance(record, dict) or "genome" not in record:
            raise ConfigError(f"{self.path}: has no genome")
        self.record = record
        self.generation = int(record.get("generation", 0))
        self.individual = int(record.get("individual", 0))
        self.seed = int(record.get("seed", 0))  # JSON's uint64 is a string
        self.fitness = float(record.get("fitness", 0.0))
        self.outcome = record.get("outcome", "OUTCOME_UNSPECIFIED")
        self.metrics = {m["name"]: float(m.get("value", 0.0)) for m in record.get("metrics", [])}
        self.genome = record["genome"]

    @property
    def genes(self):
        """The real-valued genes (the DMM's, or a hybrid's DMM half)."""
        return [float(g) for g in self.genome.get("genes", [])]

    def __repr__(self):
        return (f"Champion(generation={self.generation}, individual={self.individual}, "
                f"fitness={self.fitness!r}, outcome={self.outcome})")


class Run:
    """A run directory (README.md, "What a run writes") as DataFrames and
    objects. Tables are read when first asked for; `reload()` forgets them,
    for a run still going."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not self.path.is_dir():
            raise ConfigError(f"{self.path}: no such run directory")
        if not (self.path / _files.CONFIG).is_file():
            raise ConfigError(f"{self.path}: not a run directory (no {_files.CONFIG})")
        self._cache = {}

    def reload(self):
        self._cache.clear()

    def _table(self, name):
        if name not in self._cache:
            self._cache[name] = _frame(self.path / name)
        return self._cache[name]

    @property
    def config_file(self):
        return self.path / _files.CONFIG

    @property
    def config(self):
        """The resolved config (every default filled in) as a dict, loaded and
        checked as `sinew config` loads it."""
        if "config" not in self._cache:
            text = load_config(str(self.config_file), True, str(self.config_file), [])
            self._cache["config"] = yaml.safe_load(text) or {}
        return self._cache["config"]

    @property
    def generations(self):
        return self._table(_files.GENERATIONS)

    @property
    def species(self):
        return self._table(_files.SPECIES)

    @property
    def timings(self):
        return self._table(_files.TIMINGS)

    @property
    def individuals(self):
        return self._table(_files.INDIVIDUALS)

    @property
    def failures(self):
        return self._table(_files.FAILURES)

    @property
    def champions(self):
        """Every generation's champion, in generation order."""
        folder = self.path / _files.CHAMPIONS
        files = sorted(folder.glob("gen_*.json")) if folder.is_dir() else []
        return [Champion(f) for f in files]

    def champion(self, generation):
        path = self.path / _files.champion(generation)
        if not path.exists():
            raise ConfigError(f"{path}: no such file (the run has no generation {generation})")
        return Champion(path)

    @property
    def best(self):
        """The best champion of the run (champions/best.json)."""
        path = self.path / _files.CHAMPIONS / _files.BEST
        if not path.exists():
            raise ConfigError(f"{path}: no such file (no generation finished yet)")
        return Champion(path)

    def __repr__(self):
        return f"Run({str(self.path)!r}, generations={len(self.generations)})"


class Study:
    """A study directory (docs/experiments.md): its summary and curves as
    DataFrames, its plan as a dict, each run by treatment and seed."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not self.path.is_dir():
            raise ConfigError(f"{self.path}: no such study directory")
        if not (self.path / _files.PLAN).is_file() and not (self.path / _files.SUMMARY).is_file():
            raise ConfigError(
                f"{self.path}: not a study directory (no {_files.PLAN}, no {_files.SUMMARY})")
        self._cache = {}

    def reload(self):
        self._cache.clear()

    def _table(self, name):
        if name not in self._cache:
            self._cache[name] = _frame(self.path / name)
        return self._cache[name]

    @property
    def plan(self):
        """The study's plan (plan.yaml) as a dict."""
        path = self.path / _files.PLAN
        if not path.exists():
            raise ConfigError(f"{path}: no such file")
        try:
            return yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as e:
            raise ConfigError(f"{path}: not YAML: {str(e).splitlines()[0]}") from None

    @property
    def summary(self):
        """One row per run: treatment, replicate, seed, best fitness, ..."""
        return self._table(_files.SUMMARY)

    @property
    def curves(self):
        """Per treatment and generation: the mean best and mean fitness with
        their 95% confidence half-widths."""
        return self._table(_files.CURVES)

    @property
    def pool(self):
        return self._table(_files.POOL)

    @property
    def comparison(self):
        """comparison.md, the treatments' statistics, as text."""
        path = self.path / _files.COMPARISON
        return path.read_text() if path.exists() else ""

    @property
    def treatments(self):
        return list(dict.fromkeys(self.summary["treatment"])) if len(self.summary) else []

    def run(self, treatment, seed):
        """The run of one treatment and seed, as sinew.open_run opens it."""
        return Run(self.path / _files.study_run(treatment, seed))

    @property
    def runs(self):
        """Every run of the summary, as {(treatment, seed): Run}."""
        s = self.summary
        if not len(s):
            return {}
        return {(t, int(seed)): self.run(t, int(seed)) for t, seed in zip(s["treatment"], s["seed"])}

    def __repr__(self):
        return f"Study({str(self.path)!r}, runs={len(self.summary)})"


def open_run(path):
    """Opens a run directory: sinew.open_run("runs/quick")."""
    return Run(path)


def open_study(path):
    """Opens a study directory: sinew.open_study("studies/chapter7-hexapod")."""
    return Study(path)
