# The omni3 stack (seed 000) without the simulator: perception, controllers, arbiter.
# Entries are added by the engineers whose processes exist (one block each, keep simple).
name: omni
vars:
  robot: omni1
  dribble_params: "${source_dir}/robots/omni3/params/dribble.yaml"
  # Params files of posture, intercept and the omni fusion (empty files: the modules'
  # defaults = the project's rules); ms-campaign --rules paper / --sensing optical set them.
  posture_params: "${source_dir}/robots/omni3/params/posture.yaml"
  intercept_params: "${source_dir}/robots/omni3/params/intercept.yaml"
  fusion_params: "${source_dir}/robots/omni3/params/range_fusion_omni.yaml"
processes:
  - name: range_fusion
    command: ms-range-fusion
    args: [--robot, "${robot}", --mode, omni, --params, "${fusion_params}"]
    group: perception
  - name: posture
    command: ms-posture
    args: [--robot, "${robot}", --params, "${posture_params}"]
    group: control
  - name: arbiter
    command: ms-arbiter
    args: [--robot, "${robot}", --mode, select]
    group: control
  - name: ball_estimator
    command: ms-ball-estimator
    args: [--robot, "${robot}"]
    group: perception
  - name: intercept
    command: ms-intercept
    args: [--robot, "${robot}", --params, "${intercept_params}"]
    group: control
  - name: dribble
    command: ms-dribble
    args: [--robot, "${robot}", --params, "${dribble_params}"]
    group: control
