"""Experiments built from many runs: parameter sweeps, calibration, the paper's figures."""
