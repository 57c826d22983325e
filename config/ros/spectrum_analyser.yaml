# Defaults of the spectrum_analyser node.
/**:
  ros__parameters:
    config: ""                 # gear set used only where no rig info arrives
    window_s: 2.0              # analysis window [s] (>= 1 s for 1 Hz lines)
    hop_s: 0.25                # report interval [s]
    harmonics: 5               # harmonics 1..L of each mesh frequency
    spectrum_max_hz: 5000.0    # band of the published spectra [Hz]
