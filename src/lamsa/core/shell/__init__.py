"""The linearized curved shell (dynamic beam) of the paper."""
