"""The μs × μr sensitivity study: a grid of friction pairs over seeds, each observable's
surrogate and iso-lines, and the verdict on whether two observables pin the pair."""
