# scenarios stage: rules added by the scenarios work (see docs/results-layout.md).
