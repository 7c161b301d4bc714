"""demcal against published numbers (the thesis, Zhou et al. 2002), each in a reading
and protocol that can produce it: the plan of runs, the run records it reads first, the
tables and chains of differences, and the page and README table made from the records."""
