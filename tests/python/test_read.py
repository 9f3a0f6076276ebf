"""sinew.open_run and sinew.open_study: a run's and a study's files as
DataFrames, the resolved config as a dict, champions as objects, and
errors as sinew.ConfigError with Sinew's one-line message."""

import json

import pandas
import pytest

import sinew
from conftest import SOURCE


def test_a_run_is_its_tables(ga_run):
    run = sinew.open_run(ga_run)
    g = run.generations
    assert isinstance(g, pandas.DataFrame)
    assert list(g["generation"]) == [0, 1, 2]
    assert {"evaluations", "best_fitness", "mean_fitness", "best_individual"} <= set(g.columns)
    assert list(g["evaluations"]) == [8, 16, 24]  # evaluations so far
    assert (g["best_fitness"] >= g["mean_fitness"]).all()
    assert list(run.timings["generation"]) == [0, 1, 2]
    assert (run.timings["workers"] == 1).all()
    # No failures: the header alone, an empty table. A GA run has no species.
    assert len(run.failures) == 0 and "reason" in run.failures.columns
    assert run.species.empty
    assert run.individuals.empty  # record_individuals is off by default


def test_the_config_is_the_resolved_one(ga_run):
    run = sinew.open_run(ga_run)
    c = run.config
    assert c["name"] == "quickstart"
    assert c["ga"]["population"] == 8
    assert c["scenario"]["duration"] == 1
    assert c["generations"] == 3
    # Every default filled in: keys the quickstart file does not give.
    assert "physics" in c["scenario"] and c["scenario"]["physics"]["friction"] > 0
    assert c == sinew.load_config(ga_run / "config.yaml")


def test_champions_are_the_records(ga_run):
    run = sinew.open_run(ga_run)
    champions = run.champions
    assert [c.generation for c in champions] == [0, 1, 2]
    for c, row in zip(champions, run.generations.itertuples()):
        record = json.loads((ga_run / "champions" / f"gen_{c.generation:05d}.json").read_text())
        assert c.fitness == record["fitness"]
        assert c.individual == row.best_individual
        assert c.fitness == pytest.approx(row.best_fitness, rel=1e-9)
        assert c.outcome == "OUTCOME_OK"
        assert len(c.genes) == 128  # the quadruped's 8 groups x 4 nodes x 4 parameters
        assert c.metrics["distance"] >= 0
    best = run.best
    assert best.fitness == max(c.fitness for c in champions)
    assert run.champion(1).fitness == champions[1].fitness


def test_a_study_is_its_summary_curves_and_runs(study):
    s = sinew.open_study(study)
    assert s.treatments == ["dmm", "sc"]
    assert len(s.summary) == 4
    assert list(s.summary.columns[:4]) == ["treatment", "replicate", "seed", "best_fitness"]
    assert set(s.curves["treatment"]) == {"dmm", "sc"}
    assert sorted(s.curves["generation"].unique()) == [0, 1]
    assert s.plan["name"] == "python-test"
    assert "dmm" in s.comparison
    runs = s.runs
    assert len(runs) == 4
    for (treatment, seed), run in runs.items():
        row = s.summary[(s.summary.treatment == treatment) & (s.summary.seed == seed)].iloc[0]
        assert run.best.fitness == pytest.approx(row.best_fitness, rel=1e-9)
        assert len(run.generations) == 2
    # The NEAT treatment's runs have species.
    neat = s.run("sc", int(s.summary[s.summary.treatment == "sc"].seed.iloc[0]))
    assert {"generation", "species", "size"} <= set(neat.species.columns)
    assert neat.species["size"].groupby(neat.species["generation"]).sum().eq(6).all()


def test_missing_and_wrong_paths_are_config_errors(tmp_path, ga_run):
    with pytest.raises(sinew.ConfigError, match=r"nowhere: no such run directory$"):
        sinew.open_run(tmp_path / "nowhere")
    with pytest.raises(sinew.ConfigError, match=r"not a run directory \(no config.yaml\)"):
        sinew.open_run(tmp_path)
    with pytest.raises(sinew.ConfigError, match=r"not a study directory"):
        sinew.open_study(tmp_path)
    with pytest.raises(sinew.ConfigError, match=r"no generation 7"):
        sinew.open_run(ga_run).champion(7)
    assert issubclass(sinew.ConfigError, sinew.Error)


def test_bad_configs_raise_sinews_message(tmp_path):
    quick = SOURCE / "configs/quickstart.yaml"
    with pytest.raises(sinew.ConfigError) as e:
        sinew.load_config(quick, {"ga.popluation": 5})
    assert "unknown key; did you mean ga.population?" in str(e.value)
    assert "\n" not in str(e.value)
    with pytest.raises(sinew.ConfigError, match=r"ga\.population"):
        sinew.load_config(quick, {"ga.population": 0})
    with pytest.raises(sinew.ConfigError, match=r"missing.yaml: no such file"):
        sinew.load_config(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenario: {durration: 3}\n")
    with pytest.raises(sinew.ConfigError, match=r"bad.yaml.*scenario.durration.*unknown key"):
        sinew.load_config(bad)
    assert sinew.load_config(quick, ["ga.population=50"])["ga"]["population"] == 50
