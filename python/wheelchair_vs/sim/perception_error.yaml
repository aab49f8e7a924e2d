# Real-perception error model of the simulator (issue 14; python/wheelchair_vs/sim/perception_error.py,
# docs/perception-error.md), fitted on the pipeline of commit ad431bf (issue 13: integrity checks, hysteresis).
# Produced by: wheelchair-vs fit-perception-error --data ../shared/data --frames 8 --wobble-deg 1 --noise 2 --fps 15 --outlier-deg 5 --seed 14
# on 2026-12-15, data: ../shared/data/yud-indoor (14 images), yud-more (its forward_in_frame images),
# cmu-corridor (2 frames); each photograph as a pseudo-sequence of 8 frames (heading wobble +-1 deg,
# noise 2 DN), fit half = YUD images at even positions sorted by name, check half = odd ones.
# YUD fit half: 16 images, static (frame 0) median angular error 0.48 deg, median |x_f error| 0.0053;
# check half: 15 images, 0.76 deg, 0.0076.
model:
  x_f_bias: -0.00168              # mean signed x_f error of the 105 non-outlier frames of the fit half (standard error 0.0012); check half +0.0032
  x_f_sigma: 0.01276              # std of those errors; check half 0.0149 (103 frames); |x_f error| p90 0.0153 (check 0.0183)
  x_f_ar: 0.8938                  # 1 - rms(frame-to-frame difference)^2 / (2 sigma^2), rms diff 0.0059 (raw 0.894; check half 0.738); correlation time 0.59 s
  theta_m_bias: 0.0               # ASSUMED 0: measured mean +0.0066 on the one CMU photograph with both boundaries (8 frames), a scene's own error, not a bias
  theta_m_sigma: 0.01396          # rms θ_m error of those frames (std 0.0131); NOT in the model: the one-boundary frames (none in this fit)
  theta_m_ar: 0.4771              # as x_f_ar on the two-boundary CMU pseudo-sequence, rms diff 0.0143 (raw 0.477)
  dropout_prob: 0.02972           # start probability giving the fraction 0.1328 (17/128 fit-half frames without valid features) with the run length; check half 16/120
  dropout_burst_frames: 5         # frame-weighted mean run of consecutive frames without valid features (sum r^2 / sum r; runs [8, 1, 3, 2, 1, 1, 1], plain mean 2.4); a lower bound: a pseudo-sequence has 8 frames
  wrong_rate: 0.01869             # start probability giving the outlier fraction 0.0541 (6/111 valid frames above 5 deg) with the burst length; check half 0.0096 (1/104)
  wrong_burst_frames: 3           # mean run of consecutive outlier frames 3.0 (runs [4, 2]); a lower bound: a pseudo-sequence has 8 frames
  wrong_x_f_min: 0.0616           # smallest |x_f error| of the outlier frames (fit half; all frames when it has none); errors [5.3, 5.4, 5.4, 5.4, 5.5, 7.3] deg
  wrong_x_f_max: 0.1114           # largest |x_f error| of the outlier frames
  wrong_theta_m_min: 0.1226       # ASSUMED: atan(2 wrong_x_f_min), the boundary through the wrong vanishing point and the same foot (Δy 0.5); no θ_m outlier in the data
  wrong_theta_m_max: 0.2192       # ASSUMED: atan(2 wrong_x_f_max), likewise
  fps: 15.0                       # the frame rate the per-frame figures refer to (the simulator's camera)
