"""Signal processing (no ROS): calibrated spectra, harmonic amplitudes, order tracking,
torsional vibration from encoder edges, tuning classification, streaming analysis."""
