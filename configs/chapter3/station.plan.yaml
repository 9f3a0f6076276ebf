# Chapter 3: station keeping in four flows, 25 replicates each (fig. 3.5, 3.6),
# and the sweeping flow of sec. 3.4.
#   sinew experiment configs/chapter3/station.plan.yaml
#   sinew experiment configs/chapter3/station.plan.yaml -r 3 -g 50   # a quick look
name: chapter3-station
replicates: 25
treatments:
  - {name: trial1-front, config: trial1_front.yaml}
  - {name: trial2-rear, config: trial2_rear.yaml}
  - {name: trial3-side, config: trial3_side.yaml}
  - {name: trial4-45deg, config: trial4_45deg.yaml}
  - {name: sweeping, config: sweeping.yaml}
