"""The pure models of a calibration: samples in, predictions out. The Gaussian-process
surrogate of β over (μs, μr), the valley it predicts, the identifiability of two
observables, the friction intervals and the coverage of stated errors."""
