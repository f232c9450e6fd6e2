# The propagation and noise model of issue 3, which the shared replay oracle
# (/work/shared/data/replay/expected_output.json, "a plain dense Kalman filter
# written from the issue's equations") implements: Q from Σ|Δp| over raw VIO
# samples and S = H P Hᵀ + R N Rᵀ without VIO pose noise. The default since
# issue 14 counts distance on a low-passed path in 0.5 m chords and adds the
# VIO pose noise to S (docs/algorithms_drift_filter.md), so the oracle is
# only comparable under these settings.
distance_smoothing_s: 0
distance_step: 0
vio_position_noise: [0, 0, 0]
vio_attitude_noise: 0
