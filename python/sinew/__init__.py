"""Sinew from Python (docs/python.md): runs and studies as pandas DataFrames,
champions as objects, and evaluations in process through the worker's own
path, bit-identical to sinew-eval.

    import sinew
    run = sinew.open_run("runs/quick")
    run.generations.plot(x="generation", y="best_fitness")
    e = sinew.evaluate(run, run.best)       # == run.best.fitness, bit for bit
    run = sinew.run("configs/quickstart.yaml", {"ga.population": 20}, workers=2, out="runs/py")
"""

from ._evaluate import (Evaluation, describe_robot, evaluate, load_config, replay,
                        robot_from_urdf)
from ._launch import experiment, run
from ._runs import Champion, Run, Study, open_run, open_study
from ._sinew import ConfigError, Error, build

__all__ = ["Champion", "ConfigError", "Error", "Evaluation", "Run", "Study", "build",
           "describe_robot", "evaluate",
           "experiment", "load_config", "open_run", "open_study", "replay", "robot_from_urdf",
           "run"]
