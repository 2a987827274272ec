# report stage: rules added by the report work (see docs/results-layout.md).
