# A reduced chapter 3 study for two shared cores (docs/study-station.md):
# trial 1 (flow from the front) against trial 3 (flow from the side), 3
# replicates each, population 30, 10 generations, 30 s evaluations with a
# 15 s transient and a 0.3 m reward radius (a passive fish drifts 0.3 m by
# the first sample), instead of the dissertation's 100 x 2000 x 25 at 120 s.
#   sinew experiment configs/studies/station_reduced.plan.yaml
name: station-reduced
replicates: 3
treatments:
  - name: trial1-front
    config: ../chapter3/trial1_front.yaml
    set: [generations=10, neat.population=30, scenario.duration=30, scenario.station_keeping.transient=15,
          scenario.station_keeping.reward_radius=0.3]
  - name: trial3-side
    config: ../chapter3/trial3_side.yaml
    set: [generations=10, neat.population=30, scenario.duration=30, scenario.station_keeping.transient=15,
          scenario.station_keeping.reward_radius=0.3]
