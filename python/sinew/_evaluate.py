"""One evaluation in this process, through the worker's own path: the same
function sinew-eval calls (sinew::worker::evaluate_one), so the same genome,
config and seed give the same result bit for bit."""

import json
import os
import pathlib

import pandas
import yaml

from . import _sinew
from ._runs import Champion, Run
from ._sinew import ConfigError


class Evaluation:
    """What one evaluation gave: fitness, outcome (OUTCOME_OK, ...), metrics
    by name, the error of an outcome that is not OK, the seed it ran with,
    and with trace=True the per-step trace as a DataFrame (the columns of
    sinew-eval --trace)."""

    def __init__(self, out):
        self.fitness = out["fitness"]
        self.outcome = out["outcome"]
        self.metrics = dict(out["metrics"])
        self.error = out["error"]
        self.seed = out["seed"]
        self.trials = out["trials"]
        self.trace = None
        if "trace" in out:
            data = {}
            for name, integer, values in out["trace"]:
                data[name] = values.astype("int64") if integer else values
            self.trace = pandas.DataFrame(data)

    @property
    def ok(self):
        return self.outcome == "OUTCOME_OK"

    def __repr__(self):
        return f"Evaluation(fitness={self.fitness!r}, outcome={self.outcome})"


def _config_source(config):
    """(source, is_file, where) for the C++ loader: a path, a Run, or a dict
    (a config as sinew.load_config or Run.config give it)."""
    if isinstance(config, Run):
        return str(config.config_file), True, str(config.config_file)
    if isinstance(config, dict):
        return yaml.safe_dump(config, sort_keys=False), False, "<dict>"
    if isinstance(config, (str, os.PathLike)):
        path = pathlib.Path(config)
        if not path.exists():
            raise ConfigError(f"{path}: no such file")
        return str(path), True, str(path)
    raise TypeError(f"config: a path, a sinew.Run or a dict, not {type(config).__name__}")


def _overrides(overrides):
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{k}={_yaml_value(v)}" for k, v in overrides.items()]
    return list(overrides)


def _yaml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def load_config(config, overrides=None):
    """The resolved config (every default filled in, every key checked) as a
    dict: sinew.load_config("configs/quickstart.yaml", {"ga.population": 50})."""
    source, is_file, where = _config_source(config)
    return yaml.safe_load(_sinew.load_config(source, is_file, where, _overrides(overrides))) or {}


def _genome_source(genome):
    """(champion_json, genome_json, where)."""
    if isinstance(genome, Champion):
        return genome.json, None, str(genome.path)
    if isinstance(genome, (str, os.PathLike)):
        path = pathlib.Path(genome)
        if not path.exists():
            raise ConfigError(f"{path}: no such file")
        text = path.read_text()
        try:
            record = json.loads(text)
        except json.JSONDecodeError as e:
            raise ConfigError(f"{path}: not JSON: {e}") from None
        # A champion record has a genome; a bare genome has genes or neat.
        if isinstance(record, dict) and "genome" in record:
            return text, None, str(path)
        return None, text, str(path)
    if isinstance(genome, dict):
        if "genome" in genome:
            return json.dumps(genome), None, "<champion dict>"
        return None, json.dumps(genome), "<genome dict>"
    if isinstance(genome, (list, tuple)) or hasattr(genome, "tolist"):
        genes = [float(g) for g in (genome.tolist() if hasattr(genome, "tolist") else genome)]
        return None, json.dumps({"genes": genes}), "<genes>"
    raise TypeError("champion_or_genome: a sinew.Champion, a champion or genome JSON file, "
                    f"a genome dict or a list of genes, not {type(genome).__name__}")


def evaluate(config, champion_or_genome, seed=None, *, overrides=None, trace=False,
             physics_only=False, solve_test=False):
    """Evaluates one genome as a worker would and returns an Evaluation.

    config: a config file, a sinew.Run (its config.yaml) or a config dict.
    champion_or_genome: a sinew.Champion, a champion or bare genome JSON file,
    a genome dict ({"genes": [...]} or {"neat": {...}}) or a list of genes.
    seed: the evaluation seed; by default the champion's (0 for a genome),
    and a champion of a run with several trials is replayed trial by trial
    and scored by their mean, as the run scored it.
    overrides: {"scenario.duration": 10} or ["scenario.duration=10"], as --set.
    trace: also return the per-step trace (Evaluation.trace, a DataFrame).
    """
    source, is_file, where = _config_source(config)
    champion_json, genome_json, genome_where = _genome_source(champion_or_genome)
    if seed is not None:
        seed = int(seed)
        if seed < 0 or seed >= 2**64:
            raise ConfigError(f"seed {seed}: out of range 0 .. 2^64-1")
    out = _sinew.evaluate(source, is_file, where, _overrides(overrides), champion_json,
                          genome_json, genome_where, seed, bool(trace), bool(physics_only),
                          bool(solve_test))
    return Evaluation(out)


def replay(config, champion_or_genome, out, *, record=None, seed=None, overrides=None,
           rate=50.0):
    """Writes the evaluation's 3D replay page (one offline HTML file,
    docs/report.md) to `out` with sinew-eval --replay, and its recording
    (the gait plots of `sinew report`) to `record` if given; returns `out`.
    As sinew-eval, it writes nothing and raises sinew.Error if a champion's
    replay does not give its recorded fitness bit for bit (another config or
    overrides)."""
    import subprocess
    import tempfile

    from . import _programs

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        source, is_file, _ = _config_source(config)
        if not is_file:
            (tmp / "config.yaml").write_text(source)
            source = str(tmp / "config.yaml")
        champion_json, genome_json, where = _genome_source(champion_or_genome)
        argv = [_programs.SINEW_EVAL, "--config", source]
        if isinstance(champion_or_genome, Champion):
            argv += ["--champion", str(champion_or_genome.path)]
        elif isinstance(champion_or_genome, (str, os.PathLike)):
            argv += ["--champion" if champion_json is not None else "--genome", where]
        else:
            path = tmp / "genome.json"
            path.write_text(champion_json if champion_json is not None else genome_json)
            argv += ["--champion" if champion_json is not None else "--genome", str(path)]
        for o in _overrides(overrides):
            argv += ["--set", o]
        if seed is not None:
            argv += ["--seed", str(int(seed))]
        argv += ["--replay", str(out), "--replay-rate", repr(float(rate))]
        if record is not None:
            argv += ["--record", str(record)]
        done = subprocess.run(argv, capture_output=True, text=True)
    if done.returncode != 0:
        lines = [line for line in done.stderr.splitlines() if line.strip()]
        message = lines[-1] if lines else f"sinew-eval exited with status {done.returncode}"
        message = message.removeprefix("sinew-eval: ")
        raise (ConfigError if done.returncode == 2 else _sinew.Error)(message)
    return pathlib.Path(out)


def robot_from_urdf(path, *, on_ground=True, self_collision=False):
    """A URDF file's robot as a robot description dict (a v1.RobotDescription,
    docs/python.md, "URDF robots"), for a config's
    scenario.robot.description: {"scenario": {"robot": {"description": d}}}.
    on_ground: lift it so that its lowest point is on the ground (else the
    URDF's frame is the world's); self_collision: whether its bodies collide
    with each other. Raises sinew.ConfigError naming the element it cannot
    map."""
    path = pathlib.Path(path)
    if not path.exists():
        raise ConfigError(f"{path}: no such file")
    return yaml.safe_load(_sinew.robot_from_urdf(str(path), bool(on_ground),
                                                 bool(self_collision)))


def describe_robot(config, overrides=None):
    """The config's robot as the master sends it to the workers: a robot
    description dict (a parametric robot's bodies and joints written out)."""
    source, is_file, where = _config_source(config)
    text = _sinew.describe_robot(source, is_file, where, _overrides(overrides))
    return (yaml.safe_load(text) or {}).get("description", {})
