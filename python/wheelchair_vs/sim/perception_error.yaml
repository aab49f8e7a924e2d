# Real-perception error model of the simulator (issue 14; python/wheelchair_vs/sim/perception_error.py,
# docs/perception-error.md), fitted on the pipeline of commit 4c30c8e (issue 13: integrity checks with the
# ambiguous-frame rule, hysteresis, line tracking on as the chair's default).
# Produced by: wheelchair-vs fit-perception-error --data ../shared/data --frames 8 --wobble-deg 1 --noise 2 --fps 15 --outlier-deg 5 --seed 14
# on 2026-12-23, data: ../shared/data/yud-indoor (14 images), yud-more (its forward_in_frame images),
# cmu-corridor (2 frames); each photograph as a pseudo-sequence of 8 frames (heading wobble +-1 deg,
# noise 2 DN), fit half = YUD images at even positions sorted by name, check half = odd ones.
# YUD fit half: 16 images, static (frame 0) median angular error 0.48 deg, median |x_f error| 0.0051;
# check half: 15 images, 0.76 deg, 0.0076.
model:
  x_f_bias: -0.00207              # mean signed x_f error of the 101 non-outlier frames of the fit half (standard error 0.0013); check half +0.0029
  x_f_sigma: 0.01277              # std of those errors; check half 0.0152 (104 frames); |x_f error| p90 0.0155 (check 0.0183)
  x_f_ar: 0.8781                  # 1 - rms(frame-to-frame difference)^2 / (2 sigma^2), rms diff 0.0063 (raw 0.878; check half 0.754); correlation time 0.51 s
  theta_m_bias: 0.0               # ASSUMED 0: measured mean -0.0165 on the one CMU photograph with both boundaries (8 frames), a scene's own error, not a bias
  theta_m_sigma: 0.01799          # rms θ_m error of those frames (std 0.0076); NOT in the model: the one-boundary frames (none in this fit)
  theta_m_ar: 0.9589              # as x_f_ar on the two-boundary CMU pseudo-sequence, rms diff 0.0052 (raw 0.959)
  dropout_prob: 0.03167           # start probability giving the fraction 0.1641 (21/128 fit-half frames without valid features) with the run length; check half 15/120
  dropout_burst_frames: 6         # frame-weighted mean run of consecutive frames without valid features (sum r^2 / sum r; runs [8, 8, 2, 1, 1, 1], plain mean 3.5); a lower bound: a pseudo-sequence has 8 frames
  wrong_rate: 0.01942             # start probability giving the outlier fraction 0.0561 (6/107 valid frames above 5 deg) with the burst length; check half 0.0095 (1/105)
  wrong_burst_frames: 3           # mean run of consecutive outlier frames 3.0 (runs [4, 2]); a lower bound: a pseudo-sequence has 8 frames
  wrong_x_f_min: 0.0616           # smallest |x_f error| of the outlier frames (fit half; all frames when it has none); errors [5.3, 5.4, 5.4, 5.4, 5.5, 7.3] deg
  wrong_x_f_max: 0.1114           # largest |x_f error| of the outlier frames
  wrong_theta_m_min: 0.1226       # ASSUMED: atan(2 wrong_x_f_min), the boundary through the wrong vanishing point and the same foot (Δy 0.5); no θ_m outlier in the data
  wrong_theta_m_max: 0.2192       # ASSUMED: atan(2 wrong_x_f_max), likewise
  fps: 15.0                       # the frame rate the per-frame figures refer to (the simulator's camera)
