# baselines stage: rules added by the baselines work (see docs/results-layout.md).
