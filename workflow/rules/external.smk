# external stage: rules added by the external work (see docs/results-layout.md).
