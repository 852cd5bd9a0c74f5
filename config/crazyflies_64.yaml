# A simulated fleet of 64 in the Crazyswarm2 crazyflies.yaml layout, for large-fleet
# missions (`booby-inspection mission --uavs 64 --fleet config/crazyflies_64.yaml`).
# The radio URIs are placeholders: for real robots, list yours (config/crazyflies.yaml).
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
  cf17:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E711
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf18:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E712
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf19:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E713
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf20:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E714
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf21:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E715
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf22:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E716
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf23:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E717
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf24:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E718
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf25:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E719
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf26:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E71A
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf27:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E71B
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf28:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E71C
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf29:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E71D
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf30:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E71E
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf31:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E71F
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf32:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E720
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf33:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E721
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf34:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E722
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf35:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E723
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf36:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E724
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf37:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E725
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf38:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E726
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf39:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E727
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf40:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E728
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf41:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E729
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf42:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E72A
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf43:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E72B
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf44:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E72C
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf45:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E72D
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf46:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E72E
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf47:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E72F
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf48:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E730
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf49:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E731
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf50:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E732
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf51:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E733
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf52:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E734
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf53:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E735
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf54:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E736
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf55:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E737
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf56:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E738
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf57:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E739
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf58:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E73A
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf59:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E73B
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf60:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E73C
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf61:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E73D
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf62:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E73E
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf63:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E73F
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf64:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E740
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
