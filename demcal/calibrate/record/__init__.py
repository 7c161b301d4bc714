"""What a calibration keeps: the journal it resumes from and its bounds, the typed summary
(calibration.json), the calibration folder, and the runs it knows of as samples."""
