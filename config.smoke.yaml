# Toy-scale configuration: every rule runs, in a couple of minutes. This is what CI runs.
seed: 7
scenes:
  arch:    {kind: arch}
  sun_sky: {kind: sun_sky}
  studio:  {kind: studio}
resolution: {width: 64, height: 32}
value: luminance
sampling:
  n: [100, 200]
  rotations: 2
learning:
  kernels: [ks, kp0, kp1, kgd]
  criteria: [mle, rmse]
  noise_ratio_bounds: [0.001, 3.0]
  eval_resolution: {width: 32, height: 16}
  figure4: {scene: arch, n: 200, grid: 7}
regression:
  scene: arch
  n: 200
  image_resolution: {width: 64, height: 32}
sh_study:
  kernel: kgd
  hyper: {sg: 1.5}
  noise_ratio: 0.1
  lmax: 8
  reference_samples: 20000
  rotations: 3
  targets: [0.05, 0.1, 0.2]
  n_min: 20
  n_max: 400
  n_tolerance: 0.1
  lsq_regularization: 1.0e-4
  rotation_check: {lmax: [4, 8], n: 200, rotations: 3}
