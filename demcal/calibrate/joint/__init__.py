"""Two numbers, two unknowns: the models of β and a second observable, and the search
that proposes pairs where both match."""
