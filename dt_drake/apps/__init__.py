"""Applications on top of the Diagrams that are neither envs, training nor experiments: sweeps,
the benchmark, the soak, plotting and the hardware CLIs, and the shared CLI argument parsers.
`dt_drake.cli` dispatches to them."""
