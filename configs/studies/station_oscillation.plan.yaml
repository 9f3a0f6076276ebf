# The reduced chapter 3 study with the caudal fin's output read as an
# oscillation (docs/study-station.md, "The third output governs oscillation"):
# a reading of section 3.1.3's "the third governs oscillation of the caudal
# fin servo" (docs/controllers.md, "Servo outputs"), with chapter 3's nine
# inputs and three outputs and no clock input. Trial 1 (flow from the front)
# under servo_output amplitude and under swing, seeds 1 to 5, and trial 3
# (from the side) under amplitude, and trial 1 under amplitude with the
# controller updated every 20 ms, seeds 1 to 5; population 50, 30
# generations, the reduced study's 30 s evaluations, 15 s transient and 0.3 m
# reward radius. The oscillation runs at 2.4 Hz, the fastest +-30 degree sine
# within the servo's 8 rad/s.
#   sinew experiment configs/studies/station_oscillation.plan.yaml
name: station-oscillation
replicates: 5
treatments:
  - name: trial1-amplitude
    config: ../chapter3/trial1_front.yaml
    set: [generations=30, neat.population=50, scenario.duration=30, scenario.station_keeping.transient=15,
          scenario.station_keeping.reward_radius=0.3, scenario.controller.network.servo_output=amplitude,
          scenario.controller.network.servo_frequency=2.4]
  - name: trial1-swing
    config: ../chapter3/trial1_front.yaml
    set: [generations=30, neat.population=50, scenario.duration=30, scenario.station_keeping.transient=15,
          scenario.station_keeping.reward_radius=0.3, scenario.controller.network.servo_output=swing,
          scenario.controller.network.servo_frequency=2.4]
  - name: trial3-amplitude
    config: ../chapter3/trial3_side.yaml
    set: [generations=30, neat.population=50, scenario.duration=30, scenario.station_keeping.transient=15,
          scenario.station_keeping.reward_radius=0.3, scenario.controller.network.servo_output=amplitude,
          scenario.controller.network.servo_frequency=2.4]
  # The same as trial1-amplitude with the network and the servo's target
  # updated every 20 ms (a hobby servo's frame) instead of every 5 ms.
  - name: trial1-amplitude-20ms
    config: ../chapter3/trial1_front.yaml
    set: [generations=30, neat.population=50, scenario.duration=30, scenario.station_keeping.transient=15,
          scenario.station_keeping.reward_radius=0.3, scenario.controller.network.servo_output=amplitude,
          scenario.controller.network.servo_frequency=2.4, scenario.control_period=0.02]
