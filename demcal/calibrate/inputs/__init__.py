"""What a calibration is asked: its request and targets, and the friction space it
searches (`FrictionCase`: a pair as a case by the wall rule; `Bounds`; `Point`)."""
