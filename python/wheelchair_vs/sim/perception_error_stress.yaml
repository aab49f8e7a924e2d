# STRESS model (evaluate --perception-error stress): the real-perception error model as first fitted, on the
# pipeline before issue 13's integrity checks (wrong readings 30-58 deg off in 12.5 % of frames); kept to stress
# the supervisor's trust rule (tests/test_startup_trust.py). The current fit is perception_error.yaml.
# (issue 14; python/wheelchair_vs/sim/perception_error.py, docs/perception-error.md)
# Produced by: wheelchair-vs fit-perception-error --data ../shared/data --frames 8 --wobble-deg 1 --noise 2 --fps 15 --outlier-deg 5 --seed 14
# on 2026-12-15, data: ../shared/data/yud-indoor (14 images), yud-more (its forward_in_frame images),
# cmu-corridor (2 frames); each photograph as a pseudo-sequence of 8 frames (heading wobble +-1 deg,
# noise 2 DN), fit half = YUD images at even positions sorted by name, check half = odd ones.
# YUD fit half: 16 images, static (frame 0) median angular error 0.86 deg, median |x_f error| 0.0067;
# check half: 15 images, 1.20 deg, 0.0084.
model:
  x_f_bias: 0.00187               # mean signed x_f error of the 112 non-outlier frames of the fit half (standard error 0.0021); check half -0.0064
  x_f_sigma: 0.02235              # std of those errors; check half 0.0145 (103 frames); |x_f error| p90 0.0462 (check 0.0227)
  x_f_ar: 0.7984                  # 1 - rms(frame-to-frame difference)^2 / (2 sigma^2), rms diff 0.0142 (raw 0.798; check half 0.853); correlation time 0.30 s
  theta_m_bias: 0.0               # ASSUMED 0: measured mean +0.0183 on the one CMU photograph with both boundaries (8 frames), a scene's own error, not a bias
  theta_m_sigma: 0.02277          # rms θ_m error of those frames (std 0.0145); NOT in the model: the one-boundary photograph, rms 0.209 rad over 8 frames
  theta_m_ar: 0.6217              # as x_f_ar on the two-boundary CMU pseudo-sequence, rms diff 0.0198 (raw 0.622)
  dropout_prob: 0.0               # 0/128 fit-half frames without a vanishing point (check half 0/120)
  wrong_rate: 0.01754             # start probability giving the outlier fraction 0.1250 (16/128 valid frames above 5 deg) with the burst length; check half 0.1417 (17/120)
  wrong_burst_frames: 8           # mean run of consecutive outlier frames 8.0 (runs [8, 8]); a lower bound: a pseudo-sequence has 8 frames
  wrong_x_f_min: 0.5438           # smallest |x_f error| of the outlier frames (fit half; all frames when it has none); errors [29.6, 32.3, 42.1, 46.0, 47.3, 48.3, 49.2, 49.7, 49.8, 50.2, 50.9, 54.6, 54.9, 56.5, 56.7, 57.9] deg
  wrong_x_f_max: 1.3787           # largest |x_f error| of the outlier frames
  wrong_theta_m_min: 0.5          # ASSUMED: atan(2 wrong_x_f_min), the boundary through the wrong vanishing point and the same foot (Δy 0.5); no θ_m outlier in the data
  wrong_theta_m_max: 0.5          # ASSUMED: atan(2 wrong_x_f_max), likewise
  fps: 15.0                       # the frame rate the per-frame figures refer to (the simulator's camera)
