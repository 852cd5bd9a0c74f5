# Fleet file in the Crazyswarm2 crazyflies.yaml layout: the mission uses the first U
# enabled robots, in this order (a UAV's index = its position here).
robots:
  cf1:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E701
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf2:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E702
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf3:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E703
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf4:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E704
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf5:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E705
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf6:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E706
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf7:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E707
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf8:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E708
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf9:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E709
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf10:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E70A
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf11:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E70B
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf12:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E70C
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf13:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E70D
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf14:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E70E
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf15:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E70F
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf16:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E710
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
robot_types:
  cf21:
    motors: default
    dynamics: default
    big_quad: false
