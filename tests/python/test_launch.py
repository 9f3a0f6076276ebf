"""sinew.run and sinew.experiment: the real programs, progress as
generations are recorded, Ctrl-C as a clean interrupt, resume as the CLI's."""

import pytest

import sinew
from conftest import SOURCE

QUICK = SOURCE / "configs/quickstart.yaml"
SMALL = {"ga.population": 6, "scenario.duration": 0.5}


def test_a_run_is_the_command_lines(ga_run, tmp_path):
    seen = []
    run = sinew.run(QUICK, {"ga.population": 8, "scenario.duration": 1}, generations=3,
                    workers=1, out=tmp_path / "py", progress=seen.append, bar=False)
    assert isinstance(run, sinew.Run)
    assert [int(row["generation"]) for row in seen] == [0, 1, 2]
    # The same config and seed as the fixture's `sinew run`: the same bytes.
    assert (run.path / "generations.csv").read_bytes() == (ga_run / "generations.csv").read_bytes()
    assert run.best.fitness == sinew.open_run(ga_run).best.fitness


def test_an_interrupted_run_resumes_to_the_same_result(tmp_path):
    # Long enough (about a second) that the interrupt comes well before the end.
    whole = sinew.run(QUICK, SMALL, generations=40, workers=1, out=tmp_path / "whole", bar=False)

    def stop_after_first(row):
        if int(row["generation"]) == 0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sinew.run(QUICK, SMALL, generations=40, workers=1, out=tmp_path / "cut",
                  progress=stop_after_first, bar=False)
    cut = sinew.open_run(tmp_path / "cut")
    assert 1 <= len(cut.generations) < 40
    seen = []
    resumed = sinew.run(resume=tmp_path / "cut", workers=1, progress=seen.append, bar=False)
    assert len(resumed.generations) == 40
    assert int(seen[0]["generation"]) == len(cut.generations)  # only the new ones
    assert int(seen[-1]["generation"]) == 39
    assert (resumed.path / "generations.csv").read_bytes() == \
           (whole.path / "generations.csv").read_bytes()


def test_run_errors_are_sinews(tmp_path):
    with pytest.raises(sinew.ConfigError, match=r"unknown key; did you mean ga.population\?"):
        sinew.run(QUICK, {"ga.popluation": 6}, out=tmp_path / "x", bar=False)
    (tmp_path / "there").mkdir()
    with pytest.raises(sinew.ConfigError, match=r"there: already exists"):
        sinew.run(QUICK, SMALL, out=tmp_path / "there", bar=False)
    # One the program itself refuses: its one line, as a ConfigError.
    with pytest.raises(sinew.ConfigError, match=r"workers"):
        sinew.run(QUICK, SMALL, workers=-1, out=tmp_path / "y", bar=False)
    with pytest.raises(sinew.ConfigError, match=r"nothing.plan.yaml: no such file"):
        sinew.experiment(tmp_path / "nothing.plan.yaml")


def test_an_experiment_is_its_study(study, tmp_path):
    seen = []
    s = sinew.experiment(SOURCE / "tests/python/tiny.plan.yaml", workers=2,
                         out=tmp_path / "study", progress=lambda d, row: seen.append(d.name),
                         bar=False)
    assert isinstance(s, sinew.Study)
    assert len(seen) == 8  # 4 runs x 2 generations
    assert (s.path / "summary.csv").read_bytes() == (study / "summary.csv").read_bytes()
