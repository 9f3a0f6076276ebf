"""sinew.evaluate: one evaluation in process through the worker's path,
bit-identical to sinew-eval and to what the run recorded."""

import json
import math
import pathlib
import struct

import pandas
import pytest

import sinew
from conftest import SOURCE, sinew_eval

DATA = pathlib.Path(__file__).parent / "data"

# tests/worker/SimulationTest.cpp's golden result (Chapter6.GoldenResult): the
# default chapter 6 scenario, genome 42 of random_genome and seed 42, which
# data/chapter6_golden.champion.json holds.
GOLDEN_FITNESS = 0.09554021647745263
GOLDEN_METRICS = {"final_torso_x": -0.087738200998954977, "final_torso_y": -0.037814561349108447,
                  "final_torso_z": 0.1017475273015671,
                  "mean_torso_height": 0.11987524399795767}


def bits(x):
    return struct.pack("<d", x)


def same(evaluation, expected):
    """Fitness, outcome and every metric equal bit for bit."""
    assert bits(evaluation.fitness) == bits(expected["fitness"])
    assert evaluation.outcome == expected["outcome"]
    assert list(evaluation.metrics) == list(expected["metrics"])
    for name, value in expected["metrics"].items():
        assert bits(evaluation.metrics[name]) == bits(value), name


def test_the_golden_champion(tmp_path):
    config = tmp_path / "default.yaml"
    config.write_text("name: golden\n")  # every key its default: the chapter 6 quadruped
    champion = DATA / "chapter6_golden.champion.json"
    e = sinew.evaluate(config, champion)
    assert e.ok and e.seed == 42
    assert bits(e.fitness) == bits(GOLDEN_FITNESS)
    for name, value in GOLDEN_METRICS.items():
        assert bits(e.metrics[name]) == bits(value), name
    same(e, sinew_eval("--config", config, "--champion", champion))
    # A dict config and a list of genes are the same evaluation.
    genes = sinew.Champion(champion).genes
    same(sinew.evaluate({"name": "golden"}, genes, seed=42), sinew_eval("--config", config,
                                                                         "--champion", champion))


def test_every_champion_of_a_run_is_its_recorded_evaluation(ga_run):
    run = sinew.open_run(ga_run)
    for c in run.champions + [run.best]:
        e = sinew.evaluate(run, c)
        assert bits(e.fitness) == bits(c.fitness), c
        for name, value in c.metrics.items():
            assert bits(e.metrics[name]) == bits(value), name
        same(e, sinew_eval("--config", run.config_file, "--champion", c.path))
    # The resolved config as a dict (every key) is the same config again.
    same(sinew.evaluate(run.config, run.best),
         sinew_eval("--config", run.config_file, "--champion", run.best.path))


def test_neat_champions_of_a_study(study):
    s = sinew.open_study(study)
    for (treatment, _), run in s.runs.items():
        best = run.best
        e = sinew.evaluate(run, best)
        assert bits(e.fitness) == bits(best.fitness), treatment
        same(e, sinew_eval("--config", run.config_file, "--champion", best.path))
        if treatment == "sc":
            assert "neat" in best.genome


def test_a_champion_of_several_trials_is_their_mean(trials_run):
    run = sinew.open_run(trials_run)
    best = run.best
    e = sinew.evaluate(run, best)
    assert e.trials == 2
    assert bits(e.fitness) == bits(best.fitness)
    same(e, sinew_eval("--config", run.config_file, "--champion", best.path))
    one = sinew.evaluate(run, best, seed=best.seed)
    assert one.trials == 1
    with pytest.raises(sinew.ConfigError, match="mean of 2 trials: give a seed"):
        sinew.evaluate(run, best, trace=True)


def test_another_seed_and_overrides(ga_run):
    run = sinew.open_run(ga_run)
    best = run.best
    same(sinew.evaluate(run, best, seed=7),
         sinew_eval("--config", run.config_file, "--champion", best.path, "--seed", 7))
    half = sinew.evaluate(run, best, overrides={"scenario.duration": 0.5}, trace=True)
    same(half, sinew_eval("--config", run.config_file, "--champion", best.path, "--set",
                          "scenario.duration=0.5"))
    assert len(half.trace) == 100  # 0.5 s of 5 ms steps


def test_the_trace_is_sinew_evals(ga_run, tmp_path):
    run = sinew.open_run(ga_run)
    best = run.best
    e = sinew.evaluate(run, best, trace=True)
    assert isinstance(e.trace, pandas.DataFrame)
    csv = tmp_path / "trace.csv"
    sinew_eval("--config", run.config_file, "--champion", best.path, "--trace", csv)
    expected = pandas.read_csv(csv, float_precision="round_trip")
    assert list(e.trace.columns) == list(expected.columns)
    assert len(e.trace) == 200  # 1 s
    assert e.trace["contacts"].dtype.kind == "i" and e.trace["touch_0"].dtype.kind == "i"
    for column in expected.columns:
        assert [bits(float(v)) for v in e.trace[column]] == \
               [bits(float(v)) for v in expected[column]], column
    # The trace's final torso position is the metrics'.
    assert e.trace["torso_x"].iloc[-1] == e.metrics["final_torso_x"]


def test_bad_input_is_an_exception_never_a_crash(ga_run, tmp_path):
    run = sinew.open_run(ga_run)
    few = sinew.evaluate(run, [0.5] * 3)  # the quadruped has 128 genes
    assert few.outcome == "OUTCOME_INVALID_GENOME" and not few.ok and "128" in few.error
    assert few.fitness == 0 or math.isfinite(few.fitness)
    with pytest.raises(sinew.ConfigError, match=r"nothing.json: no such file"):
        sinew.evaluate(run, tmp_path / "nothing.json")
    broken = tmp_path / "broken.json"
    broken.write_text('{"genome": {"genes": "x"}}')
    with pytest.raises(sinew.ConfigError, match=r"broken.json: not a ChampionRecord in JSON"):
        sinew.evaluate(run, broken)
    with pytest.raises(sinew.ConfigError, match=r"unknown key"):
        sinew.evaluate(run, run.best, overrides={"scenario.durration": 1})
    with pytest.raises(sinew.ConfigError, match=r"scenario.duration"):
        sinew.evaluate(run, run.best, overrides={"scenario.duration": -1})
    xor = SOURCE / "configs/benchmarks/xor_stanley.yaml"
    with pytest.raises(sinew.ConfigError, match=r"trace need a robot"):
        sinew.evaluate(xor, {"neat": {}}, trace=True)


def test_a_replay_is_sinew_evals(ga_run, tmp_path):
    run = sinew.open_run(ga_run)
    page = sinew.replay(run, run.best, tmp_path / "replay.html", record=tmp_path / "replay.json")
    assert page == tmp_path / "replay.html"
    assert page.read_text().lstrip().lower().startswith("<!doctype html")
    recording = json.loads((tmp_path / "replay.json").read_text())
    assert recording["fitness_checked"] is True
    # Another duration is not the champion's evaluation: nothing written.
    with pytest.raises(sinew.Error, match="the replay is not the champion's evaluation"):
        sinew.replay(run, run.best, tmp_path / "other.html",
                     overrides={"scenario.duration": 0.5})
    assert not (tmp_path / "other.html").exists()
    # A bare genome (a list of genes) replays without a recorded fitness.
    sinew.replay(run, run.best.genes, tmp_path / "genes.html", seed=run.best.seed)
    assert (tmp_path / "genes.html").exists()
