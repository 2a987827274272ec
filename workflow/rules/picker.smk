# picker stage: rules added by the picker work (see docs/results-layout.md).
