# stats stage: rules added by the stats work (see docs/results-layout.md).
