"""Results and run state on disk: HDF5 recorder, checkpoints, provenance, progress, results paths."""
