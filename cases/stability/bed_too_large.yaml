# More grains than the bed can hold: refused before anything runs.
name: bed_too_large
particles: {count: 6000}
